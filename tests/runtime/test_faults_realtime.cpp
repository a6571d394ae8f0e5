// Faults of a running carry (docs/faults.md): a rogue publisher of bad samples, and nodes that
// die. In real time a bad sample is refused and counted per topic, and the run completes; in
// lockstep the same sample stops the run, naming topic and step. A simulator killed mid-run
// has every agent exit with "simulator lost" within the bound; a recorder killed mid-run in
// real time leaves the carry going, and the loss is reported.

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

namespace coop {
namespace {

using namespace fault_test;  // the shared run helpers (node_run.hpp)
const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";

// A listener outside the run that writes nothing: it watches the simulator's true object to
// know the run is under way. Its participant is not named as a node, so its readers count for
// no node's discovery wait: a reader that did could let a writer's node start before it had
// matched the node's reader it waits for, and in lockstep that reader would lose the run's
// first samples (docs/faults.md, the start of a run). A test of lost nodes watches with this
// one: a live writer of a topic that offers the lease (a Rogue's) would keep its dead node's
// topic alive to the lease rule (state writers "2 matched, 1 alive, 1 not alive").
class RunWatcher {
 public:
  explicit RunWatcher(const NodeRun& run)
      : prefix_(run.prefix),
        participant_(run.domain, profiles(run)),
        started_(participant_.reader<msg::ObjectStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kObjectState, 0))) {}

  /// Blocks until the first true object comes (the run is under way); its step, or -1.
  std::int64_t waitForTheRun(double timeout_s) {
    const auto start = Clock::now();
    msg::ObjectStateMsg m;
    while (secondsSince(start) < timeout_s) {
      if (started_.takeNewest(m)) {
        return static_cast<std::int64_t>(m.header().sequence());
      }
      started_.waitForData(0.01);
    }
    return -1;
  }

  /// Blocks until the run has reached `step` (the simulator's true object says so); false
  /// after timeout_s.
  bool waitForStep(std::uint64_t step, double timeout_s) {
    const auto start = Clock::now();
    while (currentStep() < step) {
      if (secondsSince(start) > timeout_s) {
        return false;
      }
      started_.waitForData(0.01);
    }
    return true;
  }

  /// The run's current step, from the newest true object.
  std::uint64_t currentStep() {
    msg::ObjectStateMsg m;
    if (started_.takeNewest(m)) {
      step_ = m.header().sequence();
    }
    return step_;
  }

 protected:
  // The run's set, with the nodes' liveliness lease in real time: where Fast DDS watches
  // leases, a node's reader matches only writers that offer one.
  static dds::ProfileSelection profiles(const NodeRun& run) {
    dds::ProfileSelection p{kProfiles, run.profile};
    dds::loadProfileSet(p);
    runtime::Options o;
    o.profiles = p;
    o.mode = run.realtime ? runtime::Mode::kRealTime : runtime::Mode::kLockstep;
    dds::ProfileSelection watcher =
        runtime::nodeProfiles(loadScenario(kDecentralized), o, p.identity);
    watcher.run_node = false;  // a listener outside the run: it fills no node's match count
    return watcher;
  }
  std::string prefix_;
  dds::Participant participant_;

 private:
  dds::Reader<msg::ObjectStateMsgPubSubType> started_;
  std::uint64_t step_ = 0;
};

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

// The node process of this run running `program` (its command line names the run's prefix).
pid_t pidOf(const std::string& program, const std::string& prefix) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    std::string cmd = readFile((e.path() / "cmdline").string());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find("/" + program + " ") != std::string::npos &&
        cmd.find(" " + prefix + " ") != std::string::npos) {
      return static_cast<pid_t>(std::stol(pid));
    }
  }
  return -1;
}

void killRecorder(const NodeRun& run) {
  const pid_t recorder = pidOf("coop_recorder", run.prefix);
  ASSERT_GT(recorder, 0) << "the recorder is not running";
  EXPECT_EQ(kill(recorder, SIGKILL), 0);
}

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

// ---- nodes lost ----------------------------------------------------------------------------

struct Nodes {
  std::optional<ChildProcess> recorder;
  std::vector<ChildProcess> agents;
  std::optional<ChildProcess> simulator;
  std::string log_dir;
};

Nodes startNodes(const NodeRun& run, std::size_t agents) {
  Nodes n;
  n.log_dir = run.out + "_logs";
  std::filesystem::create_directories(n.log_dir);
  auto with = [&run](std::vector<std::string> extra) {
    std::vector<std::string> a = run.args;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  n.recorder = spawn("coop_recorder", with({"--out", run.out}), n.log_dir + "/recorder.log");
  for (std::size_t i = 1; i <= agents; ++i) {
    n.agents.push_back(spawn("coop_agent", with({"--agent", std::to_string(i)}),
                             n.log_dir + "/agent_" + std::to_string(i) + ".log"));
  }
  n.simulator = spawn("coop_simulator", with({}), n.log_dir + "/simulator.log");
  return n;
}

// The node programs as the launcher starts them, without it: the agents' own reaction is what
// is tested. The bound: the lease, or without one the step timeout (2 s here) of silence
// (docs/faults.md); the agents are given that and 2 s to leave DDS.
TEST(NodesLost, RealTimeAgentsExitWithSimulatorLostWithinTheBound) {
  const LossRule rule;
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=20"});
  RunWatcher watcher(run);  // only to see the run under way
  Nodes nodes = startNodes(run, 3);
  const std::int64_t first = watcher.waitForTheRun(30.0);
  ASSERT_GE(first, 0) << "the run never started";
  ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 1000, 10.0))
      << "the run stopped before its second second";
  const auto killed = Clock::now();
  ASSERT_EQ(kill(nodes.simulator->pid(), SIGKILL), 0);
  waitFor(*nodes.simulator, 5.0);
  const double bound_s = 2.0 + 2.0;
  for (std::size_t i = 0; i < nodes.agents.size(); ++i) {
    const int code = waitFor(nodes.agents[i], bound_s + 5.0);
    const double took = secondsSince(killed);
    const std::string log = readFile(nodes.log_dir + "/agent_" + std::to_string(i + 1) + ".log");
    EXPECT_EQ(code, 1) << log;
    EXPECT_LT(took, bound_s) << log;
    const std::regex said("agent " + std::to_string(i + 1) +
                          ": simulator lost \\(([a-z ]+)\\): no state since t=[0-9.]+ s \\(step "
                          "[0-9]+\\), ([0-9.]+) ms before the loss was found");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(log, m, said)) << log;
    // Its lease or its silence found it, within the bound (the agent judges the simulator once
    // a period). The time is counted from the last state, which came before the kill.
    EXPECT_EQ(m[1].str(), rule.sign) << log;
    EXPECT_GE(std::stod(m[2].str()), rule.lease ? 0.5 * 1e3 * rule.lease_s : 2000.0) << log;
    EXPECT_LE(std::stod(m[2].str()), rule.boundMs(2.0)) << log;
    std::printf("agent %zu: exited %.3f s after the kill; %s ms of silence when found\n", i + 1,
                took, m[2].str().c_str());
  }
  // The recorder ends by itself once the simulator is gone (its status unmatched or silent).
  EXPECT_NE(waitFor(*nodes.recorder, 30.0), -1);
}

// The simulator finds the recorder lost by its lease, or without one by the silence of its
// heartbeat (the step timeout, 2 s here), and the run goes on.
TEST(NodesLost, RealTimeRunGoesOnWithoutItsRecorderAndReportsTheLoss) {
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=6"});
  RunWatcher watcher(run);
  std::int64_t killed_at_step = -1;
  const Outcome o = launch(run, [&](pid_t) {
    const std::int64_t first = watcher.waitForTheRun(30.0);
    ASSERT_GE(first, 0) << "the run never started";
    ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 1000, 10.0))
        << "the run stopped before its second second";
    killed_at_step = static_cast<std::int64_t>(watcher.currentStep());  // the step at the kill
    killRecorder(run);
  });
  EXPECT_EQ(o.exit_code, 1) << "a run without its record is not a success";
  EXPECT_NE(o.output.find("recorder (pid"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("real time: the run goes on without it"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("the simulator and every agent finished"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("stopping the others"), std::string::npos) << o.output;
  // The simulator ran every step and says when it lost the recorder.
  const nlohmann::json sim = readJson(run.out + "/runtime/simulator.json");
  ASSERT_FALSE(sim.is_null()) << o.output;
  EXPECT_EQ(sim["steps"].get<int>(), 6000);
  // The recorder, lost for good; a live node silent past its rule for a moment (the host may
  // stop this VM's CPUs for 100 ms under load: docs/benchmarks.md, Soak) counts lost until it
  // is heard again, and must end heard again.
  const nlohmann::json lost = lossOf(sim["peers_lost"], "node", "recorder");
  ASSERT_FALSE(lost.is_null()) << sim["peers_lost"].dump();
  EXPECT_TRUE(lost["lost_at_end"].get<bool>()) << lost.dump();
  expectNoOtherLostAtEnd(sim["peers_lost"], "node", "recorder");
  // Killed about 1 s into the run, found by its lease at once or 2 s of silence later.
  const LossRule rule;
  EXPECT_GT(lost["lost_at_t_s"].get<double>(), rule.lease ? 0.5 : 2.5);
  EXPECT_LT(lost["lost_at_t_s"].get<double>(), rule.lease ? 2.5 : 5.5);
  EXPECT_EQ(lost["sign"], rule.sign);
  // In steps of 1 ms from the run's step at the kill (the true object seen there comes a step
  // or two after the simulator wrote it).
  const std::int64_t found_after = lost["lost_at_step"].get<std::int64_t>() - killed_at_step;
  EXPECT_LE(found_after, static_cast<std::int64_t>(rule.boundMs(2.0)) + 5) << lost.dump();
  for (int i = 1; i <= 3; ++i) {
    const nlohmann::json agent =
        readJson(run.out + "/runtime/agent_" + std::to_string(i) + ".json");
    // The run went on: most periods answered. How many on time is the bench's figure
    // (docs/benchmarks.md); beside a disk-heavy job 81-90 % were.
    EXPECT_GT(agent["answered_in_period"].get<int>(), 3000) << agent.dump();
  }
  EXPECT_FALSE(std::filesystem::exists(run.out + "/summary.json"));
  std::printf(
      "recorder killed at step %lld, lost at t=%.3f s (%s), %lld steps later; the launch took "
      "%.2f s for a 6 s run\n",
      static_cast<long long>(killed_at_step), lost["lost_at_t_s"].get<double>(),
      lost["sign"].get<std::string>().c_str(), static_cast<long long>(found_after), o.took_s);
}

// A stop of the simulator's own loop (SIGSTOP here; the kernel's real-time cap or a host that
// stops the VM's CPUs do the same) publishes no state, so no agent has anything to answer: its
// silence meanwhile is no sign of its loss. 150 ms is three times the 50 ms silence that loses
// an agent on Fast DDS 2.9.1, and below the 0.25 s lease of 3.x.
TEST(NodesLost, AStoppedSimulatorCountsNoAgentLost) {
  NodeRun run("realtime", "shm_best_effort", {"timing.duration_s=3"});
  RunWatcher watcher(run);
  std::int64_t stopped_at_step = -1;
  const Outcome o = launch(run, [&](pid_t) {
    const std::int64_t first = watcher.waitForTheRun(30.0);
    ASSERT_GE(first, 0) << "the run never started";
    ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 1000, 10.0))
        << "the run stopped before its second second";
    const pid_t simulator = pidOf("coop_simulator", run.prefix);
    ASSERT_GT(simulator, 0) << "the simulator is not running";
    stopped_at_step = static_cast<std::int64_t>(watcher.currentStep());
    ASSERT_EQ(kill(simulator, SIGSTOP), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    ASSERT_EQ(kill(simulator, SIGCONT), 0);
  });
  EXPECT_EQ(o.exit_code, 0) << o.output;
  const nlohmann::json sim = readJson(run.out + "/runtime/simulator.json");
  ASSERT_FALSE(sim.is_null()) << o.output;
  // Judged over the stop and the second after it, where the stop's losses were found; a live
  // agent held up on its own elsewhere in the run is the bench's figure, not this test's.
  const auto in_window = [stopped_at_step](const nlohmann::json& step) {
    return step.get<std::int64_t>() >= stopped_at_step &&
           step.get<std::int64_t>() <= stopped_at_step + 1000;
  };
  for (const nlohmann::json& entry : sim["peers_lost"]) {
    EXPECT_FALSE(entry["node"] != "recorder" &&
                 (in_window(entry["lost_at_step"]) || in_window(entry["last_lost_at_step"])))
        << "stopped at step " << stopped_at_step << ": " << entry.dump();
  }
}

// The recorder is part of the lockstep barrier (the simulator runs at most a window ahead of
// it): its loss stops the run, and the launcher names it.
TEST(NodesLost, LockstepStopsWhenTheRecorderIsLost) {
  NodeRun run("lockstep", "reliable", {"timing.duration_s=30"});
  RunWatcher watcher(run);
  const Outcome o = launch(run, [&](pid_t) {
    const std::int64_t first = watcher.waitForTheRun(30.0);
    ASSERT_GE(first, 0) << "the run never started";
    // Lockstep runs at normal priority: beside stress-ng it may take seconds for a few steps.
    ASSERT_TRUE(watcher.waitForStep(static_cast<std::uint64_t>(first) + 20, 30.0))
        << "the run stopped before step " << first + 20;
    killRecorder(run);
  });
  if (HasFailure()) {  // the wait above failed: the run's own words say why
    std::printf("the run's output:\n%s\n", o.output.c_str());
  }
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("recorder (pid"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("stopping the others"), std::string::npos) << o.output;
}

}  // namespace
}  // namespace coop
