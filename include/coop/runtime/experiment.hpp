#pragma once
// The experiment runner behind `coop experiment`: every cell of an experiment file, `repeats`
// times, each run a `coop launch` child with the cell's conditions, beside a lockstep reference
// run per scenario. It writes the results folder scripts/experiment_report.py reads:
//
//   <out>/experiment.yaml, experiment.json       the file as given, and its expanded cells
//   <out>/baselines/<scenario name>/             `coop run` (lockstep) of each scenario
//   <out>/cells/<cell id>/rep<r>/                one `coop launch` each: its run folder plus
//                                                launch.log, run.json (exit code, wall time,
//                                                command) and, with `cyclictest: true`, the
//                                                timer floor measured beside it (cyclictest.txt)
//
// Runs go repeat after repeat over every cell, and with a baseline build each cell runs on both
// builds back to back: a slow minute of the machine falls on every cell and on both builds.
//
// A run whose run.json says exit code 0 for the same command, and that has its summary.json,
// is done: running the experiment again resumes where it stopped.

#include <atomic>
#include <string>

#include "coop/runtime/experiment_file.hpp"

namespace coop::runtime {

struct ExperimentRunOptions {
  std::string out_dir;          // "": results/experiments/<name>
  std::string coop_binary;      // "": this program (/proc/self/exe)
  std::string baseline_binary;  // "": none; else a second build's coop, each cell run on both
  std::string report_script;    // scripts/experiment_report.py; "" only with no_report or dry_run
  std::string default_profiles_file;  // what `coop launch` reads without --profiles
  int domain = 0;                     // DDS domain of every launch
  bool fresh = false;                 // delete earlier results of the folder first
  bool dry_run = false;               // print the command of every run, run nothing, write nothing
  bool quiet = false;                 // no progress lines
  bool no_report = false;             // do not run the report script at the end
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM: stop the run under way
};

/// The exit code runExperiment returns after a stop request, as a shell reports SIGINT.
inline constexpr int kExperimentInterrupted = 130;

/// Runs what is not done yet. Every cell's scenario (with its overrides) and profile set are
/// checked before the first run: a bad cell throws ConfigError / ProfileError at once. Returns 0
/// when every run succeeded, 1 when any failed (the others still ran), kExperimentInterrupted
/// after a stop request. Throws on what makes running impossible (no stress-ng for a CPU-load
/// cell, an unwritable folder).
int runExperiment(const Experiment& experiment, const ExperimentRunOptions& options);

/// Runs scripts/experiment_report.py on a results folder (redraws report.md, report.json and the
/// plots from what is there). Returns the path of report.md. Throws ConfigError when the folder
/// has no experiment.json, std::runtime_error when the script fails (its messages on stderr).
std::string writeExperimentReport(const std::string& results_dir, const std::string& report_script);

}  // namespace coop::runtime
