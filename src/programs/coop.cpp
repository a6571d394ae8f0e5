// coop: the project's command line. `coop run` runs scenarios in one process and writes a run
// folder per scenario. Wiring only: the work is in the core room.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "coop/core/run/run_scenario.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// A one-line progress report on a terminal, a line per 10 % otherwise (logs stay short).
class Progress {
 public:
  Progress(std::string name, double duration_s, bool quiet)
      : name_(std::move(name)),
        duration_(duration_s),
        quiet_(quiet),
        tty_(isatty(STDERR_FILENO) != 0),
        start_(Clock::now()),
        last_(start_) {}

  void update(double t_s) {
    if (quiet_) {
      return;
    }
    const auto now = Clock::now();
    const int decile = static_cast<int>(10.0 * t_s / duration_);
    const bool due = tty_ ? now - last_ > std::chrono::milliseconds(200) : decile > last_decile_;
    if (!due) {
      return;
    }
    last_ = now;
    last_decile_ = decile;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "%s[%s] t = %6.2f / %.2f s (%3.0f %%), %.1fx real time%s",
                 tty_ ? "\r" : "", name_.c_str(), t_s, duration_, 100.0 * t_s / duration_,
                 wall > 0 ? t_s / wall : 0.0, tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void done() {
    if (!quiet_ && tty_) {
      std::fprintf(stderr, "\n");
    }
  }

 private:
  std::string name_;
  double duration_;
  bool quiet_;
  bool tty_;
  Clock::time_point start_, last_;
  int last_decile_ = -1;
};

struct RunResult {
  std::string name;
  std::string folder;
  nlohmann::json summary;
};

RunResult runOne(const coop::Scenario& scenario, const std::string& folder, bool quiet) {
  Progress progress(scenario.name, scenario.duration_s, quiet);
  nlohmann::json summary =
      coop::runScenario(scenario, folder, [&progress](double t) { progress.update(t); });
  progress.done();
  return {scenario.name, folder, std::move(summary)};
}

double worstOver(const nlohmann::json& summary, const char* key) {
  double worst = 0.0;
  for (const auto& a : summary["agents"]) {
    worst = std::max(worst, a[key].get<double>());
  }
  return worst;
}

void printTable(const std::vector<RunResult>& runs) {
  std::printf("\n%-15s %-16s %12s %12s %12s %12s %10s %8s\n", "scenario", "controller",
              "rms x-x_r mm", "rms x-x_d mm", "obj rms mm", "f_int rms N", "sat max %", "RTF");
  for (const RunResult& r : runs) {
    const auto& s = r.summary;
    std::printf("%-15s %-16s %12.4f %12.4f %12.4f %12.5f %10.3f %8.1f\n", r.name.c_str(),
                s["controller"].get<std::string>().c_str(),
                1e3 * worstOver(s, "rms_actual_vs_reference_m"),
                1e3 * worstOver(s, "rms_actual_vs_desired_m"),
                1e3 * s["object"]["object_rms_vs_desired_m"].get<double>(),
                s["object"]["internal_force_rms_n"].get<double>(),
                100.0 * worstOver(s, "saturation_fraction"), s["real_time_factor"].get<double>());
  }
  std::printf(
      "(worst agent per column; x = actual tip, x_r = reference, x_d = desired, world frame)\n");
  for (const RunResult& r : runs) {
    std::printf("%s: %s (figures: python3 scripts/plot_run.py %s)\n", r.name.c_str(),
                r.folder.c_str(), r.folder.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"coop: cooperative manipulation with admittance + NTSM control (Wan, Pan, Chen)"};
  app.require_subcommand(1);

  std::vector<std::string> scenarios;
  std::vector<std::string> overrides;
  std::string out;
  bool quiet = false;
  CLI::App* run = app.add_subcommand(
      "run",
      "Run scenarios in one process (1 kHz control, deterministic, as fast as the machine allows) "
      "and write a run folder per scenario: timeseries.csv, scenario.yaml, summary.json.");
  run->add_option("scenario", scenarios, "Scenario YAML files (see scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--out", out,
                  "Run folder for one scenario (default results/<name>); with several scenarios, "
                  "the folder that holds results/<name> for each (default results)");
  run->add_option(
         "--set", overrides,
         "Override a scenario value, e.g. --set plant.coulomb_smoothing_rad_s=0.001 "
         "(dotted key path, list elements by index; repeatable; recorded in scenario.yaml)")
      ->allow_extra_args(false);
  run->add_flag("--quiet", quiet, "No progress line");

  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<RunResult> results;
    std::vector<coop::Scenario> loaded;
    for (const std::string& path : scenarios) {  // all validated before any run starts
      loaded.push_back(coop::loadScenario(path, overrides));
    }
    for (const coop::Scenario& scenario : loaded) {
      const std::string& name = scenario.name;
      std::string folder;
      if (scenarios.size() == 1) {
        folder = out.empty() ? "results/" + name : out;
      } else {
        folder = (out.empty() ? std::string("results") : out) + "/" + name;
      }
      results.push_back(runOne(scenario, folder, quiet));
    }
    printTable(results);
  } catch (const coop::ConfigError& e) {
    std::cerr << "coop: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "coop: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
