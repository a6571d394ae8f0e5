#pragma once
// The launcher: a run as one process per participant on this machine. It starts the recorder,
// the agents and the simulator (the programs beside this one), supervises them, stops all of
// them when one fails or on a stop request, and merges their statistics into summary.json.

#include <atomic>
#include <string>
#include <vector>

#include "coop/core/scenario/scenario.hpp"

namespace coop::runtime {

struct LaunchPlan {
  std::vector<std::string> arguments;  // what every node program is given (scenario, options)
  std::string out_dir;                 // the run folder
  std::string mode;                    // for the start line
  std::string profile;                 // for the start line; empty: the mode's default
  int domain = 0;
  const std::atomic<bool>* stop = nullptr;  // set on Ctrl-C
};

/// Returns 0 when every participant finished cleanly, 1 otherwise (each failure named on
/// stderr). Children get SIGTERM if the launcher dies, so none outlives it. In real time a lost
/// recorder stops nobody: the others finish the run, and the launcher still returns 1 (the run
/// folder has no summary); an agent the scenario's faults kill (SIGKILL) is expected and stops
/// nobody either. Any other failure stops every participant (docs/faults.md).
int launchProcesses(const Scenario& scenario, const LaunchPlan& plan);

}  // namespace coop::runtime
