// One real node between fake peers, over each transport: what a node does with stale,
// out-of-order, lost and non-finite samples, in lockstep (it stops, naming topic and step) and
// in real time (it refuses the sample, counts it, and falls back to its safe action), without
// a 35 s run. Fast DDS delivers between participants of one process without a transport; this
// binary turns that off (library settings), so each profile's transport really carries the
// samples.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <thread>

#include "../middleware/loopback_support.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/fastdds_compat.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/runtime/runtime.hpp"
#include "fake_peers.hpp"

namespace coop::runtime {
namespace {

// Once per process, before any participant: no intraprocess shortcut.
void useTransportsOnly() {
  static const bool done = coop::dds::compat::setIntraprocessDelivery(false);
  ASSERT_TRUE(done);
}

// Each transport's profile sets: lockstep's (reliable, deep history) and real time's. The node
// under test runs in a thread the fixture owns, so a failed assertion still joins it.
class FakePeers : public ::testing::TestWithParam<const char*> {
 protected:
  void TearDown() override {
    if (node_.joinable()) {
      node_.join();
    }
  }
  Options options(Mode mode) {
    useTransportsOnly();
    const bool udp = std::string(GetParam()) == "udp";
    const char* set = mode == Mode::kLockstep ? (udp ? "udp_reliable" : "reliable")
                                              : (udp ? "udp_loopback" : "shm_best_effort");
    Options o;
    o.profiles = {std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml", set};
    dds::loadProfileSet(o.profiles);
    o.mode = mode;
    o.domain = dds::test::testDomain();
    o.topic_prefix = dds::test::testTopic();
    o.discovery_timeout_s = 10;
    o.step_timeout_s = 3;
    return o;
  }
  /// The centralized case with `overrides`; it lives as long as the test.
  const Scenario& scenario(const std::vector<std::string>& overrides = {}) {
    scenario_ = std::make_unique<Scenario>(
        loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml", overrides));
    return *scenario_;
  }
  /// Runs a node in a thread; its statistics land in stats_, its error in error_.
  void start(std::function<nlohmann::json()> node) {
    node_ = std::thread([this, node = std::move(node)] {
      try {
        stats_ = node();
      } catch (const std::exception& e) {
        error_ = e.what();
      }
      finished_ = true;
    });
  }
  void startAgent(const Scenario& s, const Options& o) {
    start([&s, o] { return runAgent(s, o, 0); });
  }
  void join() { node_.join(); }

  std::unique_ptr<Scenario> scenario_;
  std::thread node_;
  std::atomic<bool> finished_{false};
  std::string error_;
  nlohmann::json stats_;
};

TEST_P(FakePeers, LockstepSkipsAnOlderSampleAndAnswersEachStep) {
  const Scenario& s = scenario();
  const Options o = options(Mode::kLockstep);
  test::FakeSimulator sim(s, o, 0);
  startAgent(s, o);
  ASSERT_TRUE(sim.waitReady()) << "agent 1 never ready";
  codec::Command c;
  sim.sendStep(0);
  ASSERT_TRUE(sim.takeCommand(c)) << error_;
  EXPECT_EQ(c.for_step, 0u);
  sim.sendStep(0);  // a repeat of step 0: older than the awaited step 1, skipped
  sim.sendStep(1);
  ASSERT_TRUE(sim.takeCommand(c)) << error_;
  EXPECT_EQ(c.for_step, 1u);
  EXPECT_EQ(c.status, AgentStepStatus::kOk);
  EXPECT_TRUE(c.torque.allFinite());
  sim.sendStep(3);  // step 2 lost: the agent stops, it does not guess
  join();
  // The first of step 3's topics to arrive names the loss.
  EXPECT_NE(error_.find("received step 3 while waiting for step 2"), std::string::npos) << error_;
  EXPECT_EQ(error_.rfind("agent 1: ", 0), 0u) << error_;
}

TEST_P(FakePeers, LockstepRefusesANonFiniteStateNamingTopicAndStep) {
  const Scenario& s = scenario();
  const Options o = options(Mode::kLockstep);
  test::FakeSimulator sim(s, o, 0);
  startAgent(s, o);
  ASSERT_TRUE(sim.waitReady()) << "agent 1 never ready";
  sim.sendStep(0, [](msg::AgentStateMsg& m) { m.joints().position()[1] = std::nan(""); });
  join();
  EXPECT_NE(error_.find("agent 1: state at step 0"), std::string::npos) << error_;
  EXPECT_NE(error_.find("non-finite"), std::string::npos) << error_;
  codec::Command c;
  EXPECT_FALSE(sim.takeCommand(c, 0.2)) << "a command was computed from the bad sample";
}

TEST_P(FakePeers, RealTimeRefusesABadStateThenFallsBackToItsSafeActionAndEndsOnTime) {
  // 60 steps: states for 0 .. 19 at the control rate, step 10's non-finite, then silence. A
  // stale limit of 20 periods: this test's own thread runs at normal priority, and with 5 a
  // stop of that thread of about 6 ms (the Debian 13 suite, once) had the agent on its safe
  // action at step 16, states 10 on arriving too late to be read.
  const Scenario& s = scenario({"timing.duration_s=0.06", "realtime.stale_periods=20"});
  const Options o = options(Mode::kRealTime);
  test::FakeSimulator sim(s, o, 0);
  const auto begin = std::chrono::steady_clock::now();
  startAgent(s, o);
  ASSERT_TRUE(sim.waitReady()) << "agent 1 never ready";
  bool stale_seen = false;
  bool answered_the_bad_step = false;
  std::uint64_t newest_answered = 0;
  auto inspect = [&] {  // every command on the wire, while the agent runs (a history of one)
    codec::Command c;
    while (sim.takeCommand(c, 0.0)) {  // no wait: the states keep the control rate
      newest_answered = std::max(newest_answered, c.for_step);
      answered_the_bad_step =
          answered_the_bad_step || (c.for_step == 10 && c.status == AgentStepStatus::kOk);
      if (c.status == AgentStepStatus::kStale) {
        stale_seen = true;
        EXPECT_GE(c.for_step, 20u) << "the safe action came while states were still coming";
        EXPECT_TRUE(c.torque.isApprox(sim.safeTorque(), 1e-9)) << "not gravity compensation";
      }
    }
  };
  const auto first = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < 20; ++k) {
    std::this_thread::sleep_until(first + std::chrono::milliseconds(k));  // the control rate
    if (k == 10) {
      // The agent keeps the newest state only: after a stop of this thread the late states go
      // out back to back, and the bad one must not be overwritten before the agent reads it.
      // So it goes once step 9 is answered, and the next one 3 ms after it.
      dds::test::waitUntil([&] { return inspect(), newest_answered >= 9; }, 1.0);
    }
    sim.sendStep(k, [k](msg::AgentStateMsg& m) {
      if (k == 10) {
        m.tip().pose().position().z(std::numeric_limits<double>::infinity());
      }
    });
    if (k == 10) {
      std::this_thread::sleep_for(std::chrono::milliseconds(3));
    }
    inspect();
  }
  while (!finished_) {
    inspect();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  join();
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  ASSERT_TRUE(error_.empty()) << error_;
  EXPECT_LT(took, 10.0) << "the agent waited past the simulator's last step";
  EXPECT_EQ(stats_["samples_rejected"].get<int>(), 1);
  EXPECT_GT(stats_["safe_action_periods"].get<int>(), 0);
  EXPECT_TRUE(stale_seen) << "no safe action on the wire after the states stopped";
  EXPECT_FALSE(answered_the_bad_step) << "a command was computed from the non-finite state";
}

// A sensor rate of a quarter of the control rate: states for every fourth step only, and the
// agent still answers every step from the newest state it holds, without its safe action.
TEST_P(FakePeers, RealTimeAtALowerSensorRateAnswersEveryStepFromTheHeldState) {
  // A stale limit of 5 sensor periods (20 steps): this test's own thread runs at normal
  // priority and may send a state late.
  const Scenario& s = scenario(
      {"timing.duration_s=0.04", "realtime.sensor_rate_hz=250", "realtime.stale_periods=5"});
  const Options o = options(Mode::kRealTime);
  test::FakeSimulator sim(s, o, 0);
  startAgent(s, o);
  ASSERT_TRUE(sim.waitReady()) << "agent 1 never ready";
  std::set<std::uint64_t> answered_between;  // steps without a state of their own
  auto inspect = [&] {
    codec::Command c;
    while (sim.takeCommand(c, 0.0)) {
      if (c.status == AgentStepStatus::kOk && c.for_step % 4 != 0) {
        answered_between.insert(c.for_step);
      }
    }
  };
  const auto first = std::chrono::steady_clock::now();
  for (std::uint64_t k = 0; k < 40; k += 4) {
    std::this_thread::sleep_until(first + std::chrono::milliseconds(k));
    sim.sendStep(k);
    while (std::chrono::steady_clock::now() < first + std::chrono::milliseconds(k + 4)) {
      inspect();
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  while (!finished_) {
    inspect();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  join();
  ASSERT_TRUE(error_.empty()) << error_;
  EXPECT_EQ(stats_["safe_action_periods"].get<int>(), 0);
  // A command reader of depth one may miss a few; most of the 30 steps between are seen.
  EXPECT_GE(answered_between.size(), 10u);
}

TEST_P(FakePeers, RealTimeSimulatorHoldsThenReplacesASilentAgentsCommand) {
  // Agent 2 answers only the first 50 of 300 steps, agent 3 sends non-finite torques in its
  // first five answers from step 100 on. The fake agents answer from this test's thread at
  // normal priority, beside the simulator's SCHED_FIFO loop on two cores: under load some of
  // agent 1's answers come late, and the thread may skip many steps (a state history of one),
  // so the bad answers are counted, not tied to steps, and the bounds below tell a silent agent
  // from a late one, not a perfect one.
  const Scenario& s = scenario({"timing.duration_s=0.3"});
  const Options o = options(Mode::kRealTime);
  test::FakeAgents agents(s, o);
  start([&s, o] { return runSimulator(s, o); });
  int bad_answers_left = 5;
  agents.serve(300,
               [&bad_answers_left](std::size_t i, std::uint64_t k, msg::JointTorqueCommandMsg& c) {
                 if (i == 2 && k >= 100 && bad_answers_left > 0) {
                   --bad_answers_left;
                   c.torque()[0] = std::nan("");
                 }
                 return i != 1 || k < 50;
               });
  join();
  ASSERT_TRUE(error_.empty()) << error_;
  const auto& safe = stats_["safe_torque_steps"];
  const auto& in_period = stats_["commands_in_period"];
  EXPECT_GE(safe[1].get<int>(), 300 - 50 - 3 - 5) << "agent 2 went silent after step 49";
  EXPECT_LE(in_period[1].get<int>(), 50);
  EXPECT_GE(stats_["commands_rejected"][2].get<int>(), 1);
  EXPECT_LE(stats_["commands_rejected"][2].get<int>(), 20);
  EXPECT_LT(safe[0].get<int>(), 100) << "agent 1 answered every step";
}

// Nodes started with different --set values do not run together: the simulator refuses the
// first that says ready with another scenario's digest, naming it and both digests.
TEST_P(FakePeers, TheSimulatorRefusesANodeThatLoadedAnotherScenario) {
  const Scenario& s = scenario({"timing.duration_s=0.3"});
  const Scenario other = loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml",
                                      {"timing.duration_s=0.3", "object.mass_kg=0.12"});
  ASSERT_NE(scenarioDigest(other), scenarioDigest(s));
  const Options o = options(Mode::kLockstep);
  test::FakeAgents agents(other, o);
  start([&s, o] { return runSimulator(s, o); });
  for (int k = 0; k < 100 && !finished_; ++k) {  // says ready until the simulator answers
    agents.serve(
        1, [](std::size_t, std::uint64_t, msg::JointTorqueCommandMsg&) { return true; }, 0.1);
  }
  join();
  // Whichever node's ready arrives first is named (the fake ones all carry the other digest).
  EXPECT_NE(error_.find(" loaded another scenario (digest " + digestText(scenarioDigest(other)) +
                        ", the simulator's " + digestText(scenarioDigest(s)) + ")"),
            std::string::npos)
      << error_;
  EXPECT_TRUE(error_.rfind("simulator: the recorder ", 0) == 0 ||
              error_.rfind("simulator: agent ", 0) == 0)
      << error_;
}

// Alone on its domain, a node's discovery error names what it lacks and what discovery saw of
// it: no writer discovered is a discovery problem, not a matching one.
TEST_P(FakePeers, ANodeAloneNamesWhatDiscoveryDidNotFind) {
  const Scenario& s = scenario({"timing.duration_s=0.3"});
  Options o = options(Mode::kLockstep);
  o.discovery_timeout_s = 0.5;
  startAgent(s, o);
  join();
  EXPECT_NE(error_.find("agent 1: discovery incomplete after 0.5 s: agent 1's state from the "
                        "simulator (0 of 1 matched, 0 discovered)"),
            std::string::npos)
      << error_;
  EXPECT_NE(error_.find("; 0 other participants discovered"), std::string::npos) << error_;
  start([&s, o] { return runRecorder(s, o); });
  join();
  EXPECT_NE(error_.find("recorder: discovery incomplete after 0.5 s: the plant status from the "
                        "simulator (0 of 1 matched, 0 discovered)"),
            std::string::npos)
      << error_;
}

INSTANTIATE_TEST_SUITE_P(Transports, FakePeers, ::testing::Values("shared_memory", "udp"),
                         [](const auto& param) { return std::string(param.param); });

}  // namespace
}  // namespace coop::runtime
