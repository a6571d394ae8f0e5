// The plan of an experiment (experiment.cpp runs it): the lockstep baselines and the cell
// runs, each with its command line and folder (experiment_plan.cpp); whether a run is done
// already, and the experiment's own files in its results folder (experiment_folder.cpp).
// Internal to the runtime.

#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "coop/runtime/experiment.hpp"
#include "coop/runtime/experiment_file.hpp"

namespace coop::runtime {

struct RunPlan {
  std::string label;    // "run 5 of 12 (c002-loss_percent=5, repeat 2 of 3)"
  std::string cell_id;  // "" for a baseline
  std::string folder;
  std::string log_file;
  std::vector<std::string> command;
  std::string load = "idle";            // a row of experimentLoads(), started beside the run
  std::vector<std::string> cyclictest;  // the timer floor's command beside the run, or empty
  double timeout_s = 0.0;            // a run still going after this is stopped and counted failed
  bool program_is_identity = false;  // a baseline build's run: done only by that same program
};

/// A build the cells run on: "new" (this program, or --coop) and, with --baseline, "baseline".
struct Build {
  std::string name;
  std::string coop;  // its coop program; coop_simulator, coop_agent, coop_recorder beside it
};

/// One cell on one build.
struct CellPlan {
  const ExperimentCell* cell;
  Build build;
  std::string id;  // the cell's, with "-build=baseline" on the baseline build
  std::vector<std::pair<std::string, std::string>> varied;  // the cell's, "build" first if two
  std::string scenario_name;
  std::string baseline;              // the folder under baselines/ of its lockstep reference
  int simulator_priority = 0;        // SCHED_FIFO, the scenario's: cyclictest runs at it
  double control_rate_hz = 0.0;      // the run's, after the cell's conditions
  std::vector<std::string> command;  // without --out
};

struct Plan {
  std::vector<Build> builds;
  std::vector<CellPlan> cells;
  std::vector<RunPlan> baselines;
  std::vector<RunPlan> runs;  // cells x repeats
};

std::string commandLine(const std::vector<std::string>& argv);

/// Commands name files by absolute path: a run.json's command reproduces its run from anywhere.
std::string absolutePath(const std::string& path);

/// The load's stress-ng command for a run of duration_s, its disk workers in temp_dir; empty
/// for a load that starts nothing.
std::vector<std::string> loadCommand(const std::string& load, double duration_s,
                                     const std::string& temp_dir);

/// Written beside and renamed into place: an interrupted write never leaves half a file that a
/// resume would read.
void writeFileAtomically(const std::string& path, const std::string& text);

nlohmann::json readJsonOrNull(const std::string& path);

/// A done run's wall time; nothing when the run is not done. Done: it ended with exit code 0,
/// left its summary.json, and was this same run (an edited experiment file, say a new
/// duration, makes it a new one).
std::optional<double> doneWallSeconds(const RunPlan& run);

Plan makePlan(const Experiment& e, const ExperimentRunOptions& o);

/// --fresh: the runs, the baselines and the report go; nothing else of the folder is touched.
void removeEarlierResults(const std::string& out_dir);

void writeExperimentFiles(const Experiment& e, const Plan& plan, const std::string& out_dir);

}  // namespace coop::runtime
