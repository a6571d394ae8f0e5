// Nodes of a running carry that die or stop (docs/faults.md, Nodes lost). A simulator killed
// mid-run has every agent exit with "simulator lost" within the bound; a recorder killed
// mid-run in real time leaves the carry going, and the loss is reported; in lockstep it stops
// the run. A simulator that stops for a moment counts no agent lost.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "coop/runtime/child_process.hpp"
#include "node_run.hpp"
#include "run_watcher.hpp"

namespace coop {
namespace {

using namespace fault_test;  // the shared run helpers (node_run.hpp, run_watcher.hpp)

void killRecorder(const NodeRun& run) {
  const pid_t recorder = pidOf("coop_recorder", run.prefix);
  ASSERT_GT(recorder, 0) << "the recorder is not running";
  EXPECT_EQ(kill(recorder, SIGKILL), 0);
}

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
  const std::string not_under_way = watcher.waitUntilStepsIn(1000, 10.0);  // a second in
  ASSERT_TRUE(not_under_way.empty()) << not_under_way;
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
    const std::string not_under_way = watcher.waitUntilStepsIn(1000, 10.0);  // a second in
    ASSERT_TRUE(not_under_way.empty()) << not_under_way;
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
    const std::string not_under_way = watcher.waitUntilStepsIn(1000, 10.0);  // a second in
    ASSERT_TRUE(not_under_way.empty()) << not_under_way;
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
    // Lockstep runs at normal priority: beside stress-ng it may take seconds for a few steps.
    const std::string not_under_way = watcher.waitUntilStepsIn(20, 30.0);
    ASSERT_TRUE(not_under_way.empty()) << not_under_way;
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
