// The distributed runtime as a user runs it: real-time statistics in summary.json, the launcher
// with one process per participant, and its clean stop when a participant dies.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <thread>

#include "../core/redundant_arm_kind.hpp"
#include "../middleware/loopback_support.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/threads.hpp"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/runtime.hpp"

namespace coop {
namespace {

const std::string kScenario = std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml";

std::set<std::string> segments() {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    if (n.find("fastrtps") != std::string::npos || n.find("fastdds") != std::string::npos ||
        n.find("fast_datasharing") != std::string::npos) {
      names.insert(n);
    }
  }
  return names;
}

// No participant of the run named by `prefix` is left (within 10 s of the launcher's end: a
// child killed with its parent may take a moment), and no shared-memory segment that was not
// there `before`.
void expectNothingLeft(const std::string& prefix, const std::set<std::string>& before) {
  const std::vector<std::string> left{"pgrep", "-f", "[c]oop_.*" + prefix};
  EXPECT_TRUE(dds::test::waitUntil(
      [&] { return runtime::runToEnd(left, runtime::ChildOptions{"/dev/null"}) != 0; }, 10.0))
      << "participants are still running";
  std::set<std::string> added;
  for (const std::string& s : segments()) {
    if (before.count(s) == 0) {
      added.insert(s);
    }
  }
  EXPECT_TRUE(added.empty()) << "stale shared-memory segments: " << *added.begin();
}

struct Outcome {
  int exit_code = -1;
  std::string output;
};

// Runs `coop launch` with the arguments; `during` runs once the launcher has started, and is
// given the file its output goes to.
Outcome launch(const std::vector<std::string>& args,
               const std::function<void(const std::string& log)>& during = {}) {
  std::string name = dds::test::testTopic();
  std::replace(name.begin(), name.end(), '/', '_');
  const std::string log = std::string(COOP_TEST_TMP_DIR) + "/" + name + ".log";
  std::vector<std::string> argv{COOP_BINARY, "launch"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::thread runner;
  Outcome outcome;
  int exit_code = -1;
  // A thread of its own, so `during` runs beside the launch; the child dies with this test.
  runner = std::thread([&] {
    exit_code = runtime::runToEnd(argv, runtime::ChildOptions{log, true, SIGKILL});
  });
  if (during) {
    during(log);
  }
  runner.join();
  outcome.exit_code = exit_code;
  std::ifstream in(log);
  outcome.output.assign(std::istreambuf_iterator<char>(in), {});
  return outcome;
}

// A real-time run over shared memory on this test's own domain, topics and folder.
runtime::Options realTimeOptions() {
  runtime::Options o;
  o.profiles = {std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml", "shm_best_effort"};
  dds::loadProfileSet(o.profiles);
  o.mode = runtime::Mode::kRealTime;
  o.domain = dds::test::testDomain();
  o.topic_prefix = dds::test::testTopic();
  o.out_dir = std::string(COOP_TEST_TMP_DIR) + "/" + o.topic_prefix;
  return o;
}

TEST(RealTimeRuntime, AShortRunReportsItsTimingStatistics) {
  const runtime::Options o = realTimeOptions();
  const Scenario s = loadScenario(kScenario, {"timing.duration_s=1.5"});
  const nlohmann::json summary = runtime::runInOneProcess(s, o);
  EXPECT_EQ(summary["mode"], "realtime_dds");
  EXPECT_GT(summary["steps_recorded"].get<int>(), 1000);  // most of the 1500 steps
  const nlohmann::json& sim = summary["runtime"]["simulator"];
  for (const char* key : {"wake_up_jitter_us", "compute_us"}) {
    EXPECT_EQ(sim[key]["count"].get<int>(), 1500) << key;
    EXPECT_LE(sim[key]["p50"].get<double>(), sim[key]["p99"].get<double>()) << key;
    EXPECT_LE(sim[key]["p99"].get<double>(), sim[key]["max"].get<double>()) << key;
  }
  EXPECT_TRUE(sim.contains("overruns"));
  EXPECT_EQ(sim["command_deadline_missed"].size(), 3u);
  ASSERT_EQ(summary["runtime"]["agents"].size(), 3u);
  for (const auto& agent : summary["runtime"]["agents"]) {
    EXPECT_GT(agent["wake_up_jitter_us"]["count"].get<int>(), 1000);
    EXPECT_TRUE(agent.contains("state_deadline_missed"));
    EXPECT_GT(agent["state_one_way_us"]["count"].get<int>(), 0);
  }
  // The loop really closed: the object followed the desired trajectory within millimetres.
  EXPECT_LT(summary["object"]["object_rms_vs_desired_m"].get<double>(), 0.01);
}

// Arms of four joints (a test-only kind) in real time: the real-time drivers size what they
// decode for the run's arm, so the loop closes as with the Omni.
TEST(RealTimeRuntime, ARunOnAnotherArmKindClosesTheLoop) {
  const runtime::Options o = realTimeOptions();
  std::filesystem::create_directories(o.out_dir);
  const Scenario s =
      test::centralizedOnArmKind("redundant_test", o.out_dir, {"timing.duration_s=1.5"});
  const nlohmann::json summary = runtime::runInOneProcess(s, o);
  EXPECT_EQ(summary["mode"], "realtime_dds");
  // Refused samples would leave the arms on their safe torque and the object unheld.
  EXPECT_LT(summary["object"]["object_rms_vs_desired_m"].get<double>(), 0.01);
  std::ifstream csv(o.out_dir + "/timeseries.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("a3_tau_applied_4_n_m"), std::string::npos);
}

// True when this process may use SCHED_FIFO (root or CAP_SYS_NICE): the only case in which a
// real-time priority can be checked.
bool fifoAllowed() {
  bool allowed = false;
  std::thread probe([&] {
    sched_param p{};
    p.sched_priority = 1;
    allowed = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) == 0;
  });
  probe.join();
  return allowed;
}

// The node processes of the run under `prefix`, by role ("simulator", "agent 2", ...).
std::map<std::string, pid_t> nodeProcesses(const std::string& prefix) {
  std::map<std::string, pid_t> nodes;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    std::ifstream in(e.path() / "cmdline");
    std::string cmd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find(prefix) == std::string::npos) {
      continue;
    }
    for (const char* role : {"coop_simulator", "coop_recorder", "coop_agent"}) {
      if (cmd.find(std::string("/") + role + " ") != std::string::npos) {
        std::string name = std::string(role).substr(5);
        const std::size_t at = cmd.find("--agent ");
        if (at != std::string::npos) {
          name += " " + cmd.substr(at + 8, cmd.find(' ', at + 8) - at - 8);
        }
        nodes[name] = static_cast<pid_t>(std::stol(pid));
      }
    }
  }
  return nodes;
}

// Waits up to 30 s until the run of `prefix` is under way: its five nodes are running and the
// launcher printed the run's first progress line (step 0 is past discovery and the handshake).
bool runUnderWay(const std::string& prefix, const std::string& log) {
  return dds::test::waitUntil(
      [&] {
        std::ifstream in(log);
        const std::string text((std::istreambuf_iterator<char>(in)), {});
        return text.find("] t = ") != std::string::npos && nodeProcesses(prefix).size() == 5;
      },
      30.0);
}

// Every thread of every node, Fast DDS's receive, delivery and event threads included, runs at
// its node's SCHED_FIFO priority: the scenario's 80 (simulator), 70 (agents), 20 (recorder),
// whichever way the node sets them (test_threads.cpp checks the CPU affinity).
struct Placement {
  const char* name;
  std::vector<std::string> overrides;
};

void PrintTo(const Placement& p, std::ostream* os) {
  *os << p.name;
}

class ThreadPriorities : public ::testing::TestWithParam<Placement> {};

TEST_P(ThreadPriorities, EveryThreadOfEveryNodeRunsAtItsNodesPriority) {
  if (!fifoAllowed()) {
    GTEST_SKIP() << "SCHED_FIFO is not permitted here (needs root or CAP_SYS_NICE)";
  }
  const std::string prefix = dds::test::testTopic();
  const std::string out = std::string(COOP_TEST_TMP_DIR) + "/" + prefix;
  std::vector<std::string> args{kScenario,
                                "--mode",
                                "realtime",
                                "--set",
                                "timing.duration_s=3",
                                "--out",
                                out,
                                "--domain",
                                std::to_string(dds::test::testDomain()),
                                "--topic-prefix",
                                prefix};
  for (const std::string& o : GetParam().overrides) {
    args.insert(args.end(), {"--set", o});
  }
  std::map<std::string, std::vector<dds::ThreadInfo>> threads;
  const Outcome o = launch(args, [&](const std::string& log) {
    ASSERT_TRUE(runUnderWay(prefix, log)) << "the run never got under way";
    for (const auto& [role, pid] : nodeProcesses(prefix)) {
      threads[role] = dds::threadsOf(pid);
    }
  });
  ASSERT_EQ(o.exit_code, 0) << o.output;
  ASSERT_EQ(threads.size(), 5u) << "not every node was found running";
  const std::map<std::string, int> priority{
      {"simulator", 80}, {"agent 1", 70}, {"agent 2", 70}, {"agent 3", 70}, {"recorder", 20}};
  for (const auto& [role, list] : threads) {
    EXPECT_GE(list.size(), 4u) << role << ": Fast DDS's threads are missing from the list";
    for (const dds::ThreadInfo& t : list) {
      const std::string which = role + ", thread " + std::to_string(t.tid) + " (" + t.name + ")";
      EXPECT_EQ(t.policy, SCHED_FIFO) << which;
      EXPECT_EQ(t.rt_priority, priority.at(role)) << which;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, ThreadPriorities,
                         ::testing::Values(Placement{"inherit", {}},
                                           Placement{"set_after",
                                                     {"realtime.participant_threads=set_after"}}),
                         [](const auto& param) { return std::string(param.param.name); });

// A real-time run ends with the simulator's last step on every profile: nobody waits for data
// after it, and the run exits 0.
class RealTimeEnd : public ::testing::TestWithParam<const char*> {};

TEST_P(RealTimeEnd, ARunEndsCleanlyWithTheSimulatorsLastStep) {
  const std::string prefix = dds::test::testTopic();
  const std::string out = std::string(COOP_TEST_TMP_DIR) + "/" + prefix;
  // Timed from the run's first step: starting five processes beside a loaded machine's other
  // work may take seconds, and is not what this test is about.
  auto under_way = std::chrono::steady_clock::now();
  const Outcome o =
      launch({std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml", "--mode", "realtime",
              "--profile", GetParam(), "--set", "timing.duration_s=2", "--out", out, "--domain",
              std::to_string(dds::test::testDomain()), "--topic-prefix", prefix},
             [&](const std::string& log) {
               EXPECT_TRUE(runUnderWay(prefix, log)) << "the run never got under way";
               under_way = std::chrono::steady_clock::now();
             });
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - under_way).count();
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_LT(took, 2.0 + 4.0) << "a node waited past the end (the step timeout is 5 s)";
  std::ifstream in(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  // The recorder, below the control path with a history of one, may miss rows (docs/runtime.md).
  EXPECT_GT(summary["steps_recorded"].get<int>(), 1000);
  // The loop ran: most periods answered. How many on time is the bench's figure
  // (docs/benchmarks.md); under stress-ng --cpu 2 a run of 2 s once had 88.6 %.
  for (const auto& agent : summary["runtime"]["agents"]) {
    EXPECT_GT(agent["answered_in_period"].get<int>(), 1000) << agent.dump();
  }
}

INSTANTIATE_TEST_SUITE_P(Profiles, RealTimeEnd,
                         ::testing::Values("shm_best_effort", "udp_loopback"),
                         [](const auto& param) { return std::string(param.param); });

// realtime.injected_delay: the agents that hear a neighbour hold its samples for the delay in
// wall time; agent 1 of the chain hears nobody. The scenario's own simulated delay is off.
TEST(InjectedDelay, NeighbourSamplesAreHeldForTheDelayOnTheWallClock) {
  const std::string prefix = dds::test::testTopic();
  const std::string out = std::string(COOP_TEST_TMP_DIR) + "/" + prefix;
  const Outcome o =
      launch({std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml", "--mode", "realtime",
              "--set", "timing.duration_s=1.5", "--set", "communication_delay.enabled=false",
              "--set", "realtime.injected_delay.mean_s=0.2", "--out", out, "--domain",
              std::to_string(dds::test::testDomain()), "--topic-prefix", prefix});
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json agents = nlohmann::json::parse(in)["runtime"]["agents"];
  ASSERT_EQ(agents.size(), 3u);
  EXPECT_EQ(agents[0]["injected_delay_held_ms"]["count"].get<int>(), 0) << "agent 1 hears nobody";
  for (int i : {1, 2}) {
    const nlohmann::json& held = agents[i]["injected_delay_held_ms"];
    // About 1.3 s of samples pass the 0.2 s line (two due in one period count once, the
    // newest); each is held 200 ms, give or take a period.
    EXPECT_GT(held["count"].get<int>(), 600) << held.dump();
    EXPECT_NEAR(held["p50"].get<double>(), 200.0, 1.5) << held.dump();
    EXPECT_EQ(agents[i]["injected_delay_overflow"].get<int>(), 0);
  }
}

TEST(Launcher, RunsEveryParticipantAsAProcessAndLeavesNoSegments) {
  const std::set<std::string> before = segments();
  const std::string out = std::string(COOP_TEST_TMP_DIR) + "/" + dds::test::testTopic();
  const Outcome o =
      launch({kScenario, "--set", "timing.duration_s=1", "--out", out, "--domain",
              std::to_string(dds::test::testDomain()), "--topic-prefix", dds::test::testTopic()});
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::ifstream in(out + "/summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["steps"].get<int>(), 1000);
  EXPECT_EQ(summary["runtime"]["processes"], "one per participant");
  EXPECT_EQ(summary["coop_version"], COOP_VERSION) << "the build that made the run";
  EXPECT_EQ(summary["fastdds_version"], dds::compat::versionText()) << "the middleware it ran on";
  expectNothingLeft(dds::test::testTopic(), before);
}

// Launches the full centralized scenario under `prefix` and, once it runs, sends `signal` to
// the processes `pattern` matches (pkill -f, with the prefix appended by the caller).
Outcome launchAndSignal(const std::string& prefix, const char* signal, const std::string& pattern) {
  const std::string out = std::string(COOP_TEST_TMP_DIR) + "/" + prefix;
  return launch(
      {kScenario, "--out", out, "--domain", std::to_string(dds::test::testDomain()),
       "--topic-prefix", prefix},
      [&](const std::string& log) {
        EXPECT_TRUE(runUnderWay(prefix, log)) << "the run never got under way";
        EXPECT_EQ(runtime::runToEnd({"pkill", std::string("-") + signal, "-f", pattern}), 0)
            << "nothing matched " << pattern;
      });
}

TEST(Launcher, StopsEverythingWithAClearMessageWhenAParticipantDies) {
  const std::set<std::string> before = segments();
  const std::string prefix = dds::test::testTopic();
  // Kill agent 2 without warning.
  const Outcome o = launchAndSignal(prefix, "KILL", "[c]oop_agent.*" + prefix + ".*--agent 2");
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("agent 2"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("killed by signal"), std::string::npos) << o.output;
  expectNothingLeft(prefix, before);
}

TEST(Launcher, StopsEverythingCleanlyOnCtrlC) {
  const std::set<std::string> before = segments();
  const std::string prefix = dds::test::testTopic();
  const Outcome o = launchAndSignal(prefix, "INT", "[c]oop launch.*" + prefix);
  EXPECT_NE(o.exit_code, 0);
  EXPECT_NE(o.output.find("interrupted; stopping every participant"), std::string::npos)
      << o.output;
  expectNothingLeft(prefix, before);
}

// SIGKILL leaves the launcher no time to stop anyone: its children die by their parent-death
// signal, and leave their segments as on any other stop.
TEST(Launcher, ItsChildrenDieWithItWhenItIsKilled) {
  const std::set<std::string> before = segments();
  const std::string prefix = dds::test::testTopic();
  std::size_t running = 0;
  const Outcome o =
      launch({kScenario, "--domain", std::to_string(dds::test::testDomain()), "--topic-prefix",
              prefix, "--out", std::string(COOP_TEST_TMP_DIR) + "/" + prefix},
             [&](const std::string& log) {
               EXPECT_TRUE(runUnderWay(prefix, log)) << "the run never got under way";
               running = nodeProcesses(prefix).size();
               EXPECT_EQ(runtime::runToEnd({"pkill", "-KILL", "-f", "[c]oop launch.*" + prefix}), 0)
                   << "no launcher matched";
             });
  EXPECT_EQ(running, 5u) << "the simulator, three agents and the recorder ran: " << o.output;
  const auto killed = std::chrono::steady_clock::now();
  while (!nodeProcesses(prefix).empty() &&
         std::chrono::steady_clock::now() - killed < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_TRUE(nodeProcesses(prefix).empty()) << "children outlived the launcher";
  expectNothingLeft(prefix, before);
}

// A killed run's segments go; a segment some process holds open stays.
// Serial (this file runs alone): no other test's participant is making its segments meanwhile.
TEST(ShmClean, RemovesOnlyTheSegmentsNoProcessHolds) {
  const std::string stale = "/dev/shm/fastdds_coop_test_" + std::to_string(getpid()) + "_stale";
  const std::string held = "/dev/shm/fastdds_coop_test_" + std::to_string(getpid()) + "_held";
  std::ofstream(stale) << "left by a killed run";
  std::ofstream holder(held);
  holder << "in use";
  holder.flush();
  const std::string log = std::string(COOP_TEST_TMP_DIR) + "/shm_clean.log";
  const int exit_code =
      runtime::runToEnd({COOP_BINARY, "shm-clean"}, runtime::ChildOptions{log, true});
  std::ifstream in(log);
  const std::string output((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(exit_code, 0) << output;
  EXPECT_NE(output.find("shm-clean: removed "), std::string::npos) << output;
  EXPECT_FALSE(std::filesystem::exists(stale)) << output;
  EXPECT_TRUE(std::filesystem::exists(held)) << "a segment held open was removed";
  holder.close();
  std::filesystem::remove(held);
}

// `coop summary` on folders that are not finished runs: the error names the file.
TEST(Summary, NamesTheFolderThatIsNotARun) {
  const std::string dir = std::string(COOP_TEST_TMP_DIR) + "/summary_not_a_run";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto summaryOf = [&](std::string& output) {
    const std::string log = dir + ".log";
    const int exit_code =
        runtime::runToEnd({COOP_BINARY, "summary", dir}, runtime::ChildOptions{log, true});
    std::ifstream in(log);
    output.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return exit_code;
  };
  std::string output;
  EXPECT_NE(summaryOf(output), 0);
  EXPECT_NE(output.find(dir + "/summary.json: missing"), std::string::npos) << output;
  std::ofstream(dir + "/summary.json") << "{\"steps\": 3}";
  EXPECT_NE(summaryOf(output), 0);
  EXPECT_NE(output.find(dir + "/summary.json: not a run summary"), std::string::npos) << output;
}

}  // namespace
}  // namespace coop
