// Bad samples in a running carry (docs/faults.md): a rogue publisher, and a stretch of bad
// states at one node. In real time a bad sample is refused and counted per topic, and the run
// completes; in lockstep the same sample stops the run, naming topic and step. Nodes that die
// or stop are test_nodes_lost.cpp's.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "../middleware/loopback_support.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/runtime.hpp"
#include "coop/runtime/topology.hpp"
#include "fake_peers.hpp"
#include "node_run.hpp"
#include "run_watcher.hpp"

namespace coop {
namespace {

using namespace fault_test;  // the shared run helpers (node_run.hpp)

// A RunWatcher that also writes the samples a test spoils.
class Rogue : public RunWatcher {
 public:
  explicit Rogue(const NodeRun& run)
      : RunWatcher(run),
        command_(participant_.writer<msg::JointTorqueCommandMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kCommand, 0))),
        reference_(participant_.writer<msg::ReferenceStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kReference, 1))),
        state_(participant_.writer<msg::AgentStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kState, 2))) {}

  /// A non-finite torque for agent 1 on its command topic, stamped with the current step.
  void badCommand() {
    const std::uint64_t k = currentStep();
    msg::JointTorqueCommandMsg c;
    runtime::codec::stamp(c.header(), 0, k, 1e-3 * static_cast<double>(k), msg::FRAME_AGENT_BASE);
    runtime::codec::encodeCommand({Vec3::Zero(), k, AgentStepStatus::kOk}, 0, c);
    c.torque()[1] = std::numeric_limits<double>::quiet_NaN();
    command_.write(c);
  }
  /// An infinite position in agent 2's reference, which agent 3 hears.
  void badReference() {
    const std::uint64_t k = currentStep();
    msg::ReferenceStateMsg r;
    runtime::codec::stamp(r.header(), 1, k, 1e-3 * static_cast<double>(k), msg::FRAME_WORLD);
    r.reference().pose().orientation().w(1.0);
    r.measured().pose().orientation().w(1.0);
    r.reference().pose().position().x(std::numeric_limits<double>::infinity());
    reference_.write(r);
  }
  /// A well-formed state of agent 3 for a step far beyond the run.
  void outOfRangeState() {
    msg::AgentStateMsg m;
    runtime::codec::stamp(m.header(), 2, 1000000000, 1e6, msg::FRAME_WORLD);
    m.tip().pose().orientation().w(1.0);
    m.joints().joint_count(3);
    m.agent_count(3);  // the team's size: only the step is out of range
    state_.write(m);
  }

 private:
  dds::Writer<msg::JointTorqueCommandMsgPubSubType> command_;
  dds::Writer<msg::ReferenceStateMsgPubSubType> reference_;
  dds::Writer<msg::AgentStateMsgPubSubType> state_;
};

// ---- a rogue publisher ---------------------------------------------------------------------

TEST(RoguePublisher, RealTimeRefusesItsSamplesCountsThemPerTopicAndCompletes) {
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=4"});
  Rogue rogue(run);
  std::uint64_t sent = 0;
  const Outcome o = launch(run, [&](pid_t launcher) {
    ASSERT_GE(rogue.waitForTheRun(30.0), 0) << "the run never started";
    // Through the middle of the run, a bad reference every 5 ms and, between them, a bad
    // command and an out-of-range state every 0.5 ms (a second state writer once crashed agent 3
    // as it left: Participant::closeReaders). Those two
    // topics keep one sample, and the simulator's state (agent 1's command) replaces the rogue's
    // within a period: a node refuses a rogue sample only if it takes within that window. The
    // simulator and agent 3 take on arrival.
    const auto start = Clock::now();
    while (secondsSince(start) < 1.5 && waitpid(launcher, nullptr, WNOHANG) == 0) {
      rogue.badReference();
      for (int burst = 0; burst < 10; ++burst) {
        rogue.badCommand();
        rogue.outOfRangeState();
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
      ++sent;
    }
  });
  ASSERT_EQ(o.exit_code, 0) << o.output;
  // This thread runs at normal priority beside the nodes' SCHED_FIFO loops: its sleeps overrun,
  // so it runs about 100 rounds of the 300 asked for (88-100 idle), and a few dozen are enough
  // for every count below.
  ASSERT_GE(sent, 20u);
  const nlohmann::json summary = readJson(run.out + "/summary.json");
  const nlohmann::json& topics = summary["middleware"]["topics"];
  // The simulator refused the commands, agent 3 the references.
  EXPECT_GT(topics["command"]["samples_rejected"].get<int>(), 0) << topics["command"].dump();
  EXPECT_GT(topics["reference"]["samples_rejected"].get<int>(), 0);
  // Agent 3 takes a state the moment one arrives, while it waits for its step's: a rogue state
  // replaced before that is never seen. It refused 0-6 per run (none in 4 of 10 runs), so the
  // count is printed, not asserted; FakePeers.RealTimeRefusesABadStateThenFallsBackToIts
  // SafeActionAndEndsOnTime refuses bad states deterministically.
  EXPECT_FALSE(topics.contains("desired")) << "no node reads the desired object's topic: it "
                                              "comes in the state";
  EXPECT_FALSE(summary["middleware"]["recorder_topics"].contains("command"))
      << "the recorder has the commands from the plant status";
  const nlohmann::json& rt = summary["runtime"];
  EXPECT_GT(rt["simulator"]["commands_rejected"][0].get<int>(), 0);
  EXPECT_EQ(rt["simulator"]["commands_rejected"][1].get<int>(), 0);
  EXPECT_GT(rt["agents"][2]["samples_rejected"].get<int>(), 0);
  // Agents 1 and 2 read nothing the rogue writes: agent 1 hears only the leader, and learns of
  // the others' losses from its states, not from their references.
  EXPECT_EQ(rt["agents"][0]["samples_rejected"].get<int>(), 0);
  EXPECT_EQ(rt["agents"][1]["samples_rejected"].get<int>(), 0);
  // The carry went on: the object followed, and no node was counted lost. The bound says it
  // went on, not how well (docs/benchmarks.md measures that): under load the rogue's stolen
  // history slots and the nodes' late periods add up (23.7 mm RMS seen in CI with a build
  // beside it; a lost grip leaves the object metres off).
  EXPECT_LT(summary["object"]["object_rms_vs_desired_m"].get<double>(), 0.05);
  // A node may be counted lost for a moment when a loaded machine stalls it past
  // agent_lost_after_s (50 ms); none may stay lost.
  for (const nlohmann::json& lost : rt["simulator"]["peers_lost"]) {
    EXPECT_FALSE(lost["lost_at_end"].get<bool>()) << lost.dump();
  }
  for (const nlohmann::json& agent : rt["agents"]) {
    for (const nlohmann::json& lost : agent["agents_lost"]) {
      EXPECT_FALSE(lost["lost_at_end"].get<bool>()) << lost.dump();
    }
  }
  std::printf(
      "rogue: %llu rounds (a reference, ten commands and ten states each); "
      "refused: command %d, reference %d, state %d\n",
      static_cast<unsigned long long>(sent), topics["command"]["samples_rejected"].get<int>(),
      topics["reference"]["samples_rejected"].get<int>(),
      topics["state"]["samples_rejected"].get<int>());
}

TEST(RoguePublisher, LockstepStopsOnItsSampleNamingTopicAndStep) {
  NodeRun run("lockstep", "reliable", {"timing.duration_s=20"});
  Rogue rogue(run);
  const Outcome o = launch(run, [&](pid_t) {
    ASSERT_GE(rogue.waitForTheRun(30.0), 0) << "the run never started";
    rogue.badCommand();
  });
  EXPECT_NE(o.exit_code, 0) << o.output;
  // The simulator names it (the recorder reads no command: it has them from the plant status).
  const std::regex named("agent 1's command at step [0-9]+.*non-finite");
  EXPECT_TRUE(std::regex_search(o.output, named)) << o.output;
  EXPECT_NE(o.output.find("stopping the others"), std::string::npos) << o.output;
}

// ---- a bad stretch on the state topic, at the node -----------------------------------------

// States 10 .. 29 of 80 are non-finite: the agent refuses each, counts it on its state topic,
// sends its safe action once the last good one is stale, and answers again when good states
// come back.
TEST(BadSamples, AStretchOfBadStatesGivesTheSafeActionThenTheAgentAnswersAgain) {
  runtime::Options o;
  o.profiles = {kProfiles, "shm_best_effort"};
  dds::loadProfileSet(o.profiles);
  // The fake simulator and the agent share this process (runInOneProcess's reason).
  o.profiles.overrides.without_liveliness = true;
  o.mode = runtime::Mode::kRealTime;
  o.domain = dds::test::testDomain();
  o.topic_prefix = dds::test::testTopic();
  o.discovery_timeout_s = 10;
  o.step_timeout_s = 3;
  // Centralized: nobody hears agent 1's reference, so it is not written. At
  // 200 Hz: this thread, at normal priority beside the agent's SCHED_FIFO threads, takes 1-2 ms
  // to write a step's three samples on a loaded VM, and at 1 kHz it fell behind the agent's
  // schedule by more than the stale limit, so the safe action (rightly) went on.
  const Scenario s = loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml",
                                  {"timing.control_rate_hz=200", "realtime.sensor_rate_hz=200",
                                   "timing.duration_s=0.4", "realtime.stale_periods=5"});
  const auto period = std::chrono::microseconds(static_cast<long>(1e6 * s.controlPeriod()));
  runtime::test::FakeSimulator sim(s, o, 0);
  nlohmann::json stats;
  std::string error;
  std::atomic<bool> finished{false};
  std::thread agent([&] {
    try {
      stats = runtime::runAgent(s, o, 0);
    } catch (const std::exception& e) {
      error = e.what();
    }
    finished = true;
  });
  if (!sim.waitReady()) {
    agent.join();
    FAIL() << "agent 1 never ready: " << error;
  }
  std::uint64_t stale_after_good = 0;  // safe actions sent once good states came back
  std::uint64_t ok_after_stretch = 0;
  std::uint64_t first_stale = 0;
  auto inspect = [&] {
    runtime::codec::Command c;
    while (sim.takeCommand(c, 0.0)) {
      if (c.status == AgentStepStatus::kStale) {
        first_stale = first_stale == 0 ? c.for_step : first_stale;
        stale_after_good += c.for_step >= 36 ? 1 : 0;
      }
      ok_after_stretch += c.status == AgentStepStatus::kOk && c.for_step >= 30 ? 1 : 0;
    }
  };
  const auto first = Clock::now();
  for (std::uint64_t k = 0; k < 80; ++k) {
    std::this_thread::sleep_until(first + static_cast<long>(k) * period);
    sim.sendStep(k, [k](msg::AgentStateMsg& m) {
      if (k >= 10 && k < 30) {
        m.joints().velocity()[0] = std::numeric_limits<double>::infinity();
      }
    });
    inspect();
  }
  while (!finished) {
    inspect();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  agent.join();
  ASSERT_TRUE(error.empty()) << error;
  // A history of one may drop a few of the twenty; most reach the agent and are refused.
  EXPECT_GE(stats["samples_rejected"].get<int>(), 10);
  EXPECT_LE(stats["samples_rejected"].get<int>(), 20);
  int state_rejected = -1;
  for (const auto& r : stats["middleware"]["topics"]) {
    if (r["kind"] == "state") {
      state_rejected = r["samples_rejected"].get<int>();
    } else {
      EXPECT_EQ(r["samples_rejected"].get<int>(), 0) << r["topic"];
    }
  }
  EXPECT_EQ(state_rejected, stats["samples_rejected"].get<int>()) << "counted on its topic";
  // The safe action from the stale limit on (state 9 was the last good one): 20 bad periods
  // less the 5 of the limit, give or take the test thread's own timing: it runs at normal
  // priority, and under stress-ng its late states add safe actions (up to 40 of 80 seen).
  EXPECT_GE(stats["safe_action_periods"].get<int>(), 10);
  EXPECT_LE(stats["safe_action_periods"].get<int>(), 50);
  EXPECT_GE(first_stale, 14u) << "the safe action before the last good state was stale";
  // Fifty periods after the stretch; this thread, at normal priority, takes the commands from a
  // history of one and misses some (under stress-ng, up to three quarters of them).
  EXPECT_GE(ok_after_stretch, 5u) << "the agent did not answer again";
  // Forty-four periods after the stretch; a few safe actions when this thread is late.
  EXPECT_LE(stale_after_good, 10u) << "the safe action went on after good states came back";
}

}  // namespace
}  // namespace coop
