#include "coop/runtime/launcher.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "coop/runtime/child_process.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/runtime.hpp"

namespace coop::runtime {
namespace {

using Clock = std::chrono::steady_clock;

struct Child {
  std::string name;
  std::optional<ChildProcess> process;  // empty while it waits to rejoin
  /// Started again with `--rejoin` this long after the scenario's kill (0: never).
  double rejoin_after_s = 0.0;
  std::function<ChildProcess()> restart;
  Clock::time_point restart_at = Clock::time_point::max();
};

// A node program; it gets SIGTERM if the launcher dies, even by SIGKILL.
ChildProcess spawn(const std::string& program, std::vector<std::string> args) {
  args.insert(args.begin(), program);
  return ChildProcess(args, ChildOptions{"", false, SIGTERM});
}

// What the launcher tolerates in real time, where the carry matters more than its record: the
// recorder's failure (reported, counted as a failure, stops nobody) and the SIGKILL of an agent
// the scenario's faults kill (reported, not a failure).
struct Tolerated {
  std::string spare;                       // the recorder in real time; empty: none
  std::vector<std::string> killed_agents;  // "agent 2", ...
  bool spared = false;                     // the spare failed
};

enum class EndKind { kClean, kExpected, kFailure, kSpared };

// What a child's end means for the run, reported on stderr when it is not a clean one.
EndKind judgeEnd(Child& c, const ChildProcess& ended, bool stopping, Tolerated& tolerated) {
  if (ended.succeeded()) {
    return EndKind::kClean;
  }
  const auto& killed = tolerated.killed_agents;
  if (!stopping && ended.killedBy(SIGKILL) &&
      std::find(killed.begin(), killed.end(), c.name) != killed.end()) {
    std::fprintf(stderr,
                 "coop launch: %s (pid %d) %s, as the scenario's faults declare; real time: "
                 "the others carry on without it\n",
                 c.name.c_str(), ended.pid(), ended.describeEnd().c_str());
    if (c.rejoin_after_s > 0.0) {
      c.restart_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(c.rejoin_after_s));
      c.rejoin_after_s = 0.0;  // once
    }
    return EndKind::kExpected;
  }
  if (!stopping && c.name == tolerated.spare) {
    tolerated.spared = true;
    std::fprintf(stderr,
                 "coop launch: %s (pid %d) %s; real time: the run goes on without it (no "
                 "summary.json; timeseries.csv ends where it stopped)\n",
                 c.name.c_str(), ended.pid(), ended.describeEnd().c_str());
    return EndKind::kSpared;
  }
  if (!stopping) {
    std::fprintf(stderr, "coop launch: %s (pid %d) %s; stopping the others\n", c.name.c_str(),
                 ended.pid(), ended.describeEnd().c_str());
  }
  return EndKind::kFailure;
}

// Starts a child whose rejoin time has come; true while it runs or waits to rejoin.
bool restartIfDue(Child& c, bool stopping) {
  if (!c.process && !stopping && Clock::now() >= c.restart_at) {
    c.restart_at = Clock::time_point::max();
    c.process = c.restart();
    std::fprintf(stderr, "coop launch: %s started again (pid %d) to rejoin the run\n",
                 c.name.c_str(), c.process->pid());
  }
  return c.process.has_value() || c.restart_at != Clock::time_point::max();
}

// Watches the children until all have ended: the first failure, or a stop request, sends
// every other one SIGTERM, and SIGKILL 5 s later. Returns the number of failures.
int supervise(std::vector<Child>& children, const std::atomic<bool>* stop, Tolerated& tolerated) {
  int failures = 0;
  bool stopping = false;
  auto deadline = Clock::time_point::max();
  auto stopAll = [&](int signal_number) {
    for (Child& c : children) {
      if (c.process) {
        c.process->signal(signal_number);
      }
    }
  };
  auto beginStop = [&] {
    stopping = true;
    stopAll(SIGTERM);
    deadline = Clock::now() + std::chrono::seconds(5);
  };
  for (bool any_running = true; any_running;) {
    any_running = false;
    for (Child& c : children) {
      any_running = restartIfDue(c, stopping) || any_running;
      if (!c.process || !c.process->ended()) {
        continue;
      }
      const ChildProcess ended = std::move(*c.process);
      c.process.reset();
      const EndKind kind = judgeEnd(c, ended, stopping, tolerated);
      failures += kind == EndKind::kFailure || kind == EndKind::kSpared ? 1 : 0;
      if (kind == EndKind::kFailure && !stopping) {
        beginStop();
      }
    }
    if (!stopping && stop != nullptr && stop->load()) {
      std::fprintf(stderr, "coop launch: interrupted; stopping every participant\n");
      ++failures;
      beginStop();
    }
    if (stopping && Clock::now() > deadline) {
      stopAll(SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return failures;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in) : nlohmann::json();
}

}  // namespace

int launchProcesses(const Scenario& scenario, const LaunchPlan& plan) {
  const std::filesystem::path here = std::filesystem::read_symlink("/proc/self/exe").parent_path();
  std::vector<Child> children;
  auto start = [&](const std::string& name, const std::string& program,
                   const std::vector<std::string>& extra) {
    std::vector<std::string> args = plan.arguments;
    args.insert(args.end(), extra.begin(), extra.end());
    Child child;
    child.name = name;
    child.process = spawn((here / program).string(), args);
    children.push_back(std::move(child));
  };
  const std::string stats_dir = plan.out_dir + "/runtime";
  std::filesystem::create_directories(stats_dir);
  auto agentStats = [&](std::size_t i) {
    return stats_dir + "/agent_" + std::to_string(i + 1) + ".json";
  };
  start("recorder", "coop_recorder", {"--out", plan.out_dir});
  for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
    const std::vector<std::string> extra{"--agent", std::to_string(i + 1), "--stats-out",
                                         agentStats(i)};
    start("agent " + std::to_string(i + 1), "coop_agent", extra);
    const AgentFault* fault = faultOf(scenario.faults, i);
    if (plan.mode == modeName(Mode::kRealTime) && fault != nullptr && fault->rejoin_after_s > 0.0) {
      std::vector<std::string> args = plan.arguments;
      args.insert(args.end(), extra.begin(), extra.end());
      args.push_back("--rejoin");
      const std::string program = (here / "coop_agent").string();
      children.back().rejoin_after_s = fault->rejoin_after_s;
      children.back().restart = [program, args] { return spawn(program, args); };
    }
  }
  start("simulator", "coop_simulator", {"--stats-out", stats_dir + "/simulator.json"});
  std::fprintf(stderr, "coop launch: started %zu processes (%s, profile %s, domain %d)\n",
               children.size(), plan.mode.c_str(),
               plan.profile.empty() ? "default" : plan.profile.c_str(), plan.domain);
  Tolerated tolerated;
  if (plan.mode == modeName(Mode::kRealTime)) {
    tolerated.spare = "recorder";
    for (const AgentFault& f : scenario.faults.lost_agents) {
      tolerated.killed_agents.push_back("agent " + std::to_string(f.agent + 1));
    }
  }
  const int failures = supervise(children, plan.stop, tolerated);
  if (tolerated.spared && failures == 1) {
    std::fprintf(stderr,
                 "coop launch: the simulator and every agent finished; the run has no record "
                 "(the recorder was lost): their statistics are in %s\n",
                 stats_dir.c_str());
  }
  if (failures != 0) {
    return 1;
  }
  nlohmann::json agents = nlohmann::json::array();
  for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
    const nlohmann::json stats = readJson(agentStats(i));
    agents.push_back(stats.is_null() && faultOf(scenario.faults, i) != nullptr
                         ? nlohmann::json{{"killed_by_the_scenario", i + 1}}
                         : stats);
  }
  mergeRuntimeStats(plan.out_dir, {{"processes", "one per participant"},
                                   {"simulator", readJson(stats_dir + "/simulator.json")},
                                   {"agents", agents}});
  return 0;
}

}  // namespace coop::runtime
