// coop: the project's command line. `coop run` runs scenarios in one process and writes a run
// folder per scenario; `coop launch` runs one over Fast DDS; `coop experiment` runs an
// experiment file's cells as launches and `coop report` redraws its report. Wiring only: the
// work is in the core and runtime rooms.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "command_line.hpp"
#include "coop/core/run/run_scenario.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/middleware/shared_memory.hpp"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/experiment.hpp"
#include "coop/runtime/experiment_file.hpp"
#include "coop/runtime/launcher.hpp"
#include "coop/runtime/runtime.hpp"
#include "coop/runtime/topology.hpp"
#include "node_cli.hpp"
#include "progress.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct RunResult {
  std::string name;
  std::string folder;
  nlohmann::json summary;
};

RunResult runOne(const coop::Scenario& scenario, const std::string& folder, bool quiet) {
  coop::programs::Progress progress(scenario.name, scenario.duration_s, quiet);
  nlohmann::json summary =
      coop::runScenario(scenario, folder, [&progress](double t) { progress.update(t); });
  progress.done();
  return {scenario.name, folder, std::move(summary)};
}

double worstOver(const nlohmann::json& summary, const char* key) {
  double worst = 0.0;
  for (const auto& a : summary.at("agents")) {
    worst = std::max(worst, a.at(key).get<double>());
  }
  return worst;
}

// One row of the comparison table; throws nlohmann::json::exception on a summary that lacks
// a value.
std::string tableRow(const RunResult& r) {
  const nlohmann::json& s = r.summary;
  char row[256];
  std::snprintf(row, sizeof(row), "%-15s %-16s %12.4f %12.4f %12.4f %12.5f %10.3f %8.1f",
                r.name.c_str(), s.at("controller").get<std::string>().c_str(),
                1e3 * worstOver(s, "rms_actual_vs_reference_m"),
                1e3 * worstOver(s, "rms_actual_vs_desired_m"),
                1e3 * s.at("object").at("object_rms_vs_desired_m").get<double>(),
                s.at("object").at("internal_force_rms_n").get<double>(),
                100.0 * worstOver(s, "saturation_fraction"),
                s.at("real_time_factor").get<double>());
  return row;
}

void printTable(const std::vector<RunResult>& runs) {
  std::printf("\n%-15s %-16s %12s %12s %12s %12s %10s %8s\n", "scenario", "controller",
              "rms x-x_r mm", "rms x-x_d mm", "obj rms mm", "f_int rms N", "sat max %", "RTF");
  for (const RunResult& r : runs) {
    std::printf("%s\n", tableRow(r).c_str());
  }
  std::printf(
      "(worst agent per column; x = actual tip, x_r = reference, x_d = desired, world frame)\n");
  const std::string plot_script = coop::programs::dataDir() + "/scripts/plot_run.py";
  for (const RunResult& r : runs) {
    std::printf("%s: %s (figures: /usr/bin/python3 %s %s)\n", r.name.c_str(), r.folder.c_str(),
                plot_script.c_str(), r.folder.c_str());
  }
}

// ---- coop launch -------------------------------------------------------------------------

// --plot and --plot-format of `coop run` and `coop launch`.
struct FigureArgs {
  bool plot = false;
  std::string format;  // png, pdf or svg; given alone it implies --plot

  bool wanted() const { return plot || !format.empty(); }
};

void addFigureOptions(CLI::App* cmd, FigureArgs& f, const char* what) {
  cmd->add_flag("--plot", f.plot, what);
  cmd->add_option("--plot-format", f.format,
                  "File format of the figures: png, pdf or svg (default png); implies --plot")
      ->check(CLI::IsMember({"png", "pdf", "svg"}));
}

// Draws each run folder's figures with scripts/plot_run.py (Debian's interpreter, which has
// python3-matplotlib, whatever else is first on PATH).
// One call per folder: given several, the script also draws their comparison (into an --out).
void plot(const std::vector<RunResult>& runs, const FigureArgs& figures) {
  const std::string format = figures.format.empty() ? "png" : figures.format;
  const std::string script = coop::programs::dataDir() + "/scripts/plot_run.py";
  for (const RunResult& r : runs) {
    // No shell: a folder named with quotes or spaces reaches the script as it is.
    const int exit_code =
        coop::runtime::runToEnd({"/usr/bin/python3", script, "--format", format, r.folder});
    if (exit_code != 0) {
      throw std::runtime_error("drawing the figures of " + r.folder + " failed (" + script +
                               " exited with " + std::to_string(exit_code) + ")");
    }
  }
}

int launch(const coop::runtime::NodeCli& cli, std::string out, bool in_process,
           const FigureArgs& figures) {
  const coop::Scenario scenario = coop::loadScenario(cli.scenario, cli.overrides);
  if (out.empty()) {
    out = "results/" + scenario.name + "_dds";
  }
  coop::runtime::Options options = cli.options(coop::runtime::defaultProfilesFile(), in_process);
  options.out_dir = out;
  options.stop = &coop::runtime::stopFlag();
  coop::runtime::checkFaultsRunnable(scenario, options);
  const std::set<std::string> segments_before = coop::dds::sharedMemorySegments();
  int rc = 0;
  if (in_process) {
    coop::programs::Progress progress(scenario.name, scenario.duration_s, false);
    options.on_recorded = [&progress](double t_s) { progress.update(t_s); };
    coop::runtime::runInOneProcess(scenario, options);
    progress.done();
  } else {
    rc = coop::runtime::launchProcesses(
        scenario, {cli.arguments(), out, cli.mode, cli.profile, cli.domain, options.stop});
  }
  // Segments of participants that did not close (a crash, a SIGKILL): new ones no live process
  // maps. A concurrent run's segments are mapped by its processes.
  if (const std::size_t removed = coop::dds::removeStaleSegments(segments_before)) {
    std::fprintf(stderr, "coop launch: removed %zu stale shared-memory segments\n", removed);
  }
  if (rc != 0) {
    return rc;
  }
  std::ifstream in(out + "/summary.json");
  RunResult result{scenario.name, out, nlohmann::json::parse(in)};
  printTable({result});
  if (figures.wanted()) {
    plot({result}, figures);
  }
  return 0;
}

// ---- the command line ----------------------------------------------------------------------

struct RunArgs {
  std::vector<std::string> scenarios;
  std::vector<std::string> overrides;
  std::string out;
  bool quiet = false;
  FigureArgs figures;
};

struct LaunchArgs {
  coop::runtime::NodeCli node;
  std::string out;
  bool in_process = false;
  FigureArgs figures;
};

struct ExperimentArgs {
  std::string file;
  std::vector<std::string> overrides;
  coop::runtime::ExperimentRunOptions options;
};

std::string reportScript() {
  return coop::programs::dataDir() + "/scripts/experiment_report.py";
}

CLI::App* addExperimentCommand(CLI::App& app, ExperimentArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "Run an experiment file (see experiments/): a lockstep reference per scenario, rate and "
      "build, then every cell of its matrix as a `coop launch`, repeat after repeat, each beside "
      "its load (and cyclictest, with `cyclictest: true`), one run folder each; then the report "
      "(scripts/experiment_report.py: report.md with the targets' verdicts, report.json, plots). "
      "Runs already done are skipped, so rerunning the same command after Ctrl-C or a failure "
      "resumes it.");
  cmd->add_option("file", a.file, "Experiment YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", a.overrides,
                  "Override a value of the file, e.g. --set duration_s=10 --set "
                  "'matrix.load=[idle]' (dotted key path, the key must be in the file; "
                  "repeatable)");
  cmd->add_option("--baseline", a.options.baseline_binary,
                  "A second build's coop program (for instance the previous main built in a "
                  "worktree): every cell runs on both builds back to back, and the report gives "
                  "each build's figures beside the other's");
  cmd->add_option("--out", a.options.out_dir,
                  "Results folder (default results/experiments/<name>): experiment.json, "
                  "baselines/<scenario>/, cells/<cell id>/rep<r>/, report.md");
  cmd->add_option("--domain", a.options.domain,
                  "DDS domain id of every launch (another one keeps a concurrent experiment or "
                  "test apart)")
      ->check(coop::programs::checkedBy(coop::runtime::nodeOptionRow("--domain").rule));
  cmd->add_flag("--fresh", a.options.fresh,
                "Delete the folder's earlier runs, baselines and report first, and run everything");
  cmd->add_flag("--dry-run", a.options.dry_run,
                "Check every cell, print the command of each run (marking those done already) and "
                "exit without running or writing anything");
  cmd->add_flag("--quiet", a.options.quiet,
                "No progress lines (failures and the report's path are still printed)");
  cmd->add_flag("--no-report", a.options.no_report,
                "Do not write the report at the end (`coop report FOLDER` writes it later)");
  return cmd;
}

int runExperimentFile(ExperimentArgs& a) {
  const coop::runtime::Experiment experiment = coop::runtime::loadExperiment(a.file, a.overrides);
  a.options.report_script = reportScript();
  a.options.default_profiles_file = coop::runtime::defaultProfilesFile();
  a.options.stop = &coop::runtime::stopFlag();
  return coop::runtime::runExperiment(experiment, a.options);
}

CLI::App* addRunCommand(CLI::App& app, RunArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run scenarios in one process (1 kHz control, deterministic, as fast as the machine allows) "
      "and write a run folder per scenario: timeseries.csv, scenario.yaml, summary.json.");
  cmd->add_option("scenario", a.scenarios, "Scenario YAML files (see scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", a.out,
                  "Run folder for one scenario (default results/<name>); with several scenarios, "
                  "the folder that holds results/<name> for each (default results)");
  cmd->add_option("--set", a.overrides,
                  "Override a scenario value, e.g. --set plant.coulomb_smoothing_rad_s=0.001 "
                  "(dotted key path, list elements by index; repeatable; recorded in "
                  "scenario.yaml)")
      ->allow_extra_args(false);
  cmd->add_flag("--quiet", a.quiet, "No progress line");
  addFigureOptions(cmd, a.figures, "Draw each run's figures into its folder (scripts/plot_run.py)");
  return cmd;
}

CLI::App* addLaunchCommand(CLI::App& app, LaunchArgs& a) {
  CLI::App* cmd = app.add_subcommand(
      "launch",
      "Run a scenario distributed over Fast DDS: the simulator, one controller per agent and the "
      "recorder as separate processes on this machine (or as threads of this one with "
      "--in-process); stops them all on Ctrl-C or when one fails.");
  a.node.add(*cmd, false);
  cmd->add_option("--out", a.out, "Run folder (default results/<name>_dds)");
  addFigureOptions(cmd, a.figures, "Draw the run's figures into its folder (scripts/plot_run.py)");
  cmd->add_flag("--in-process", a.in_process,
                "Every participant as a thread of this process (intraprocess delivery)");
  return cmd;
}

void printSummaries(const std::vector<std::string>& folders) {
  std::vector<RunResult> results;
  for (const std::string& folder : folders) {
    const std::string path = folder + "/summary.json";
    std::ifstream in(path);
    if (!in) {
      throw std::runtime_error(path + ": missing (not a finished run folder)");
    }
    try {
      const nlohmann::json summary = nlohmann::json::parse(in);
      results.push_back({summary.at("scenario").get<std::string>(), folder, summary});
      tableRow(results.back());  // every value the table needs is there
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": not a run summary (" + e.what() + ")");
    }
  }
  printTable(results);
}

void runScenarios(const RunArgs& a) {
  std::vector<coop::Scenario> loaded;
  for (const std::string& path : a.scenarios) {  // all validated before any run starts
    loaded.push_back(coop::loadScenario(path, a.overrides));
  }
  std::vector<RunResult> results;
  for (const coop::Scenario& scenario : loaded) {
    const std::string folder =
        a.scenarios.size() == 1
            ? (a.out.empty() ? "results/" + scenario.name : a.out)
            : (a.out.empty() ? std::string("results") : a.out) + "/" + scenario.name;
    results.push_back(runOne(scenario, folder, a.quiet));
  }
  printTable(results);
  if (a.figures.wanted()) {
    plot(results, a.figures);
  }
}

// CLI11 would say only that a subcommand is required: name the word that is not one.
std::optional<int> rejectUnknownCommand(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    return std::nullopt;
  }
  std::string known;
  for (const CLI::App* sub : app.get_subcommands({})) {
    if (sub->get_name() == argv[1]) {
      return std::nullopt;
    }
    known += (known.empty() ? "" : ", ") + sub->get_name();
  }
  std::fprintf(stderr,
               "coop: error: '%s' is not a coop command (commands: %s)\n"
               "See 'coop --help'.\n",
               argv[1], known.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"coop: cooperative manipulation with admittance + NTSM control (Wan, Pan, Chen)"};
  coop::programs::commonOptions(app, "coop");
  app.require_subcommand(1);
  RunArgs run;
  LaunchArgs launch_args;
  ExperimentArgs experiment;
  std::string report_folder;
  std::vector<std::string> summary_folders;
  addRunCommand(app, run);
  CLI::App* launch_cmd = addLaunchCommand(app, launch_args);
  CLI::App* experiment_cmd = addExperimentCommand(app, experiment);
  CLI::App* report_cmd = app.add_subcommand(
      "report",
      "Redraw the report of a `coop experiment` results folder (report.md, report.json, plots) "
      "from the runs it holds, without running anything.");
  report_cmd->add_option("folder", report_folder, "Results folder (holds experiment.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  CLI::App* summary_cmd = app.add_subcommand(
      "summary",
      "Print the comparison table of finished run folders (of `coop run` or `coop launch`) from "
      "their summary.json.");
  summary_cmd->add_option("folder", summary_folders, "Run folders")
      ->required()
      ->check(CLI::ExistingDirectory);
  CLI::App* topics_cmd = app.add_subcommand(
      "topics",
      "Print the topics of a run: each kind, its IDL type, its writers and its readers, and "
      "whether a reader wakes its node or is polled (Markdown, as in docs/runtime.md).");
  CLI::App* shm_clean_cmd = app.add_subcommand(
      "shm-clean",
      "Remove the Fast DDS shared-memory segments in /dev/shm that no live process maps or holds "
      "open: what a killed run left behind. Segments of running participants stay.");

  if (const auto rc = rejectUnknownCommand(app, argc, argv)) {
    return *rc;
  }
  if (const auto rc = coop::programs::parse(app, argc, argv, "coop")) {
    return *rc;
  }

  if (topics_cmd->parsed()) {
    std::fputs(coop::runtime::topicTableMarkdown().c_str(), stdout);
    return 0;
  }
  if (shm_clean_cmd->parsed()) {
    return coop::runtime::reportErrors("coop", [] {
      const std::size_t removed = coop::dds::removeStaleSegments({});
      std::printf("shm-clean: removed %zu unused Fast DDS segment%s from /dev/shm\n", removed,
                  removed == 1 ? "" : "s");
    });
  }
  if (summary_cmd->parsed()) {
    return coop::runtime::reportErrors("coop", [&] { printSummaries(summary_folders); });
  }
  if (report_cmd->parsed()) {
    return coop::runtime::reportErrors("coop", [&] {
      std::printf("report: %s\n",
                  coop::runtime::writeExperimentReport(report_folder, reportScript()).c_str());
    });
  }
  if (experiment_cmd->parsed()) {
    coop::runtime::installStopHandlers();
    int rc = 0;
    const int error =
        coop::runtime::reportErrors("coop", [&] { rc = runExperimentFile(experiment); });
    return error != 0 ? error : rc;
  }
  if (launch_cmd->parsed()) {
    coop::runtime::installStopHandlers();
    return coop::runtime::reportErrors("coop", [&] {
      if (launch(launch_args.node, launch_args.out, launch_args.in_process, launch_args.figures) !=
          0) {
        throw std::runtime_error("the distributed run did not complete");
      }
    });
  }
  return coop::runtime::reportErrors("coop", [&] { runScenarios(run); });
}
