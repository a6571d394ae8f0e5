// What the tests of a running carry's faults share (test_faults_realtime.cpp,
// test_nodes_lost.cpp, test_agent_lost.cpp): a run's names and node arguments, `coop launch` and
// the node programs as children of the test, the run folder's loss records, and how this Fast DDS
// finds a lost node.

#pragma once

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../middleware/loopback_support.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/fastdds_compat.hpp"
#include "coop/runtime/child_process.hpp"

namespace coop::fault_test {

using Clock = std::chrono::steady_clock;
using runtime::ChildOptions;
using runtime::ChildProcess;
inline const std::string kDecentralized =
    std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml";

inline double secondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json();
}

// One run's names: domain, topic prefix, run folder, and the arguments every node is given.
struct NodeRun {
  explicit NodeRun(const char* mode, const char* profile_set, std::vector<std::string> overrides,
                   const std::string& scenario = kDecentralized)
      : domain(dds::test::testDomain()),
        prefix(dds::test::testTopic()),
        profile(profile_set),
        realtime(std::string(mode) == "realtime") {
    std::string name = prefix;
    std::replace(name.begin(), name.end(), '/', '_');
    out = std::string(COOP_TEST_TMP_DIR) + "/" + name;
    std::filesystem::remove_all(out);
    args = {scenario,
            "--mode",
            mode,
            "--profile",
            profile_set,
            "--domain",
            std::to_string(domain),
            "--topic-prefix",
            prefix,
            "--step-timeout",
            "2"};
    for (const std::string& o : overrides) {
      args.insert(args.end(), {"--set", o});
    }
  }
  int domain;
  std::string prefix;
  std::string profile;
  bool realtime;
  std::string out;
  std::vector<std::string> args;
};

// A child process running `program` beside the coop binary, its output in `log`; it dies with
// this test (parent-death signal).
inline ChildProcess spawn(const std::string& program, const std::vector<std::string>& args,
                          const std::string& log) {
  std::vector<std::string> argv{std::filesystem::path(COOP_BINARY).parent_path().string() + "/" +
                                program};
  argv.insert(argv.end(), args.begin(), args.end());
  return ChildProcess(argv, ChildOptions{log, true, SIGKILL});
}

// Waits for `child` up to timeout_s; its exit code, or -1 (then killed) when it did not end.
inline int waitFor(ChildProcess& child, double timeout_s) {
  if (!child.waitFor(timeout_s)) {
    child.signal(SIGKILL);
    child.wait();
    return -1;
  }
  return child.exitCode();
}

struct Outcome {
  int exit_code = -1;
  std::string output;
  double took_s = 0.0;
};

// `coop launch` with the run's arguments; `during` runs beside it once it has started.
inline Outcome launch(const NodeRun& run, const std::function<void(pid_t)>& during = {}) {
  std::vector<std::string> args{"launch"};
  args.insert(args.end(), run.args.begin(), run.args.end());
  args.insert(args.end(), {"--out", run.out});
  const std::string log = run.out + ".log";
  const auto start = Clock::now();
  ChildProcess coop = spawn("coop", args, log);
  if (during) {
    during(coop.pid());
  }
  Outcome o;
  o.exit_code = waitFor(coop, 120.0);
  o.took_s = secondsSince(start);
  o.output = readFile(log);
  return o;
}

// The entry of `list` (peers_lost, agents_lost) whose `key` is `value`, or null.
inline nlohmann::json lossOf(const nlohmann::json& list, const char* key,
                             const nlohmann::json& value) {
  for (const nlohmann::json& entry : list) {
    if (entry[key] == value) {
      return entry;
    }
  }
  return nlohmann::json();
}

// Every other entry ended with its node heard again.
inline void expectNoOtherLostAtEnd(const nlohmann::json& list, const char* key,
                                   const nlohmann::json& value) {
  for (const nlohmann::json& entry : list) {
    if (entry[key] != value) {
      EXPECT_FALSE(entry["lost_at_end"].get<bool>()) << entry.dump();
    }
  }
}

// How the nodes of a real-time run find a lost peer on this Fast DDS (docs/faults.md, Nodes
// lost): by the scenario's liveliness lease where it finds a dead writer, else by silence.
struct LossRule {
  bool lease = dds::compat::kLeaseFindsDeadWriters;
  double lease_s = loadScenario(kDecentralized).realtime.liveliness_lease_s;
  const char* sign = lease ? "liveliness lost" : "silent";
  /// The longest a loss may take to be found after the node's last sample [ms]: the lease, the
  /// stale limit's grace (3 periods), a period for the judging loop and a period for Fast
  /// DDS's lease timer, and one stop of the kernel's real-time throttling (50 ms, which held up
  /// the four-arm run's finding once in 10: docs/faults.md); or the step timeout (2 s), two
  /// periods and the same stop (beside a disk-heavy job the agents found a killed simulator
  /// 30 ms late, all three together, and the simulator the recorder 9 ms late: docs/benchmarks.md,
  /// Soak).
  double boundMs(double step_timeout_s) const {
    constexpr double kMachineStopMs = 50.0;
    return lease ? 1e3 * lease_s + 5.0 + kMachineStopMs
                 : 1e3 * step_timeout_s + 2.0 + kMachineStopMs;
  }
};

}  // namespace coop::fault_test
