// coop: the project's command line. `coop run` runs scenarios in one process and writes a run
// folder per scenario. Wiring only: the work is in the core room.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "coop/core/run/run_scenario.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "node_cli.hpp"
#include "progress.hpp"
#include "runtime.hpp"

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
  for (const RunResult& r : runs) {
    std::printf("%s: %s (figures: /usr/bin/python3 scripts/plot_run.py %s)\n", r.name.c_str(),
                r.folder.c_str(), r.folder.c_str());
  }
}

// ---- coop launch -------------------------------------------------------------------------

std::set<std::string> sharedMemorySegments() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev/shm", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("fastrtps_", 0) == 0 || name.rfind("sem.fastrtps_", 0) == 0 ||
        name.rfind("fast_datasharing_", 0) == 0) {
      names.insert(name);
    }
  }
  return names;
}

// The /dev/shm names some live process has mapped (from every /proc/<pid>/maps): the segments
// and named semaphores still in use.
std::set<std::string> mappedSharedMemory() {
  std::set<std::string> names;
  std::error_code ec;
  for (const auto& process : std::filesystem::directory_iterator("/proc", ec)) {
    std::ifstream maps(process.path() / "maps");
    std::string line;
    while (std::getline(maps, line)) {
      const std::size_t at = line.find("/dev/shm/");
      if (at != std::string::npos) {
        std::string name = line.substr(at + 9);
        const std::size_t deleted = name.find(" (deleted)");
        names.insert(deleted == std::string::npos ? name : name.substr(0, deleted));
      }
    }
  }
  return names;
}

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = true;
};

pid_t spawn(const std::string& program, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& a : args) {
    argv.push_back(const_cast<char*>(a.c_str()));
  }
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execv(program.c_str(), argv.data());
    std::perror(("coop: cannot start " + program).c_str());
    _exit(127);
  }
  if (pid < 0) {
    throw std::runtime_error("cannot fork to start " + program);
  }
  return pid;
}

std::string describeExit(int status) {
  if (WIFEXITED(status)) {
    return "exited with status " + std::to_string(WEXITSTATUS(status));
  }
  if (WIFSIGNALED(status)) {
    return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
  }
  return "stopped";
}

// Starts the recorder, the agents and the simulator as processes; stops all of them when one
// fails or on Ctrl-C. Returns 0 when every one finished cleanly.
// Draws each run folder's figures with scripts/plot_run.py (Debian's interpreter, which has
// python3-matplotlib, whatever else is first on PATH).
void plot(const std::vector<RunResult>& runs) {
  std::string command =
      "/usr/bin/python3 '" + std::string(COOP_SOURCE_DIR) + "/scripts/plot_run.py'";
  for (const RunResult& r : runs) {
    command += " '" + r.folder + "'";
  }
  if (std::system(command.c_str()) != 0) {
    throw std::runtime_error("drawing the figures failed (" + command + ")");
  }
}

int launchProcesses(const coop::Scenario& scenario, const coop::runtime::NodeCli& cli,
                    const std::string& out) {
  const std::filesystem::path here = std::filesystem::read_symlink("/proc/self/exe").parent_path();
  const std::vector<std::string> common = cli.arguments();
  std::vector<Child> children;
  auto start = [&](const std::string& name, const std::string& program,
                   std::vector<std::string> extra) {
    std::vector<std::string> args = common;
    args.insert(args.end(), extra.begin(), extra.end());
    children.push_back({name, spawn((here / program).string(), args), true});
  };
  const std::string stats_dir = out + "/runtime";
  std::filesystem::create_directories(stats_dir);
  start("recorder", "coop_recorder", {"--out", out});
  for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
    start("agent " + std::to_string(i + 1), "coop_agent",
          {"--agent", std::to_string(i + 1), "--stats-out",
           stats_dir + "/agent_" + std::to_string(i + 1) + ".json"});
  }
  start("simulator", "coop_simulator", {"--stats-out", stats_dir + "/simulator.json"});
  std::fprintf(stderr, "coop launch: started %zu processes (%s, profile %s, domain %d)\n",
               children.size(), cli.mode.c_str(),
               cli.profile.empty() ? "default" : cli.profile.c_str(), cli.domain);

  int failures = 0;
  bool stopping = false;
  auto stopAll = [&](int signal_number) {
    for (Child& c : children) {
      if (c.running) {
        kill(c.pid, signal_number);
      }
    }
  };
  auto stop_deadline = std::chrono::steady_clock::time_point::max();
  for (;;) {
    bool any_running = false;
    for (Child& c : children) {
      if (!c.running) {
        continue;
      }
      int status = 0;
      const pid_t done = waitpid(c.pid, &status, WNOHANG);
      if (done == c.pid) {
        c.running = false;
        const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
        if (!ok && !stopping) {
          std::fprintf(stderr, "coop launch: %s (pid %d) %s; stopping the others\n", c.name.c_str(),
                       c.pid, describeExit(status).c_str());
        }
        if (!ok) {
          ++failures;
          if (!stopping) {
            stopping = true;
            stopAll(SIGTERM);
            stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
          }
        }
      } else {
        any_running = true;
      }
    }
    if (!any_running) {
      break;
    }
    if (!stopping && coop::runtime::stopFlag().load()) {
      std::fprintf(stderr, "coop launch: interrupted; stopping every participant\n");
      stopping = true;
      ++failures;
      stopAll(SIGTERM);
      stop_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    }
    if (stopping && std::chrono::steady_clock::now() > stop_deadline) {
      stopAll(SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (failures != 0) {
    return 1;
  }
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    return in ? nlohmann::json::parse(in) : nlohmann::json();
  };
  nlohmann::json agents = nlohmann::json::array();
  for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
    agents.push_back(read(stats_dir + "/agent_" + std::to_string(i + 1) + ".json"));
  }
  coop::runtime::mergeRuntimeStats(out, {{"processes", "one per participant"},
                                         {"simulator", read(stats_dir + "/simulator.json")},
                                         {"agents", agents}});
  return 0;
}

int launch(const coop::runtime::NodeCli& cli, std::string out, bool in_process, bool figures) {
  const coop::Scenario scenario = coop::loadScenario(cli.scenario, cli.overrides);
  if (out.empty()) {
    out = "results/" + scenario.name + "_dds";
  }
  coop::runtime::Options options = cli.options(coop::runtime::defaultProfilesFile(), in_process);
  options.out_dir = out;
  options.stop = &coop::runtime::stopFlag();
  const std::set<std::string> segments_before = sharedMemorySegments();
  int rc = 0;
  if (in_process) {
    coop::programs::Progress progress(scenario.name, scenario.duration_s, false);
    options.on_recorded = [&progress](double t_s) { progress.update(t_s); };
    coop::runtime::runInOneProcess(scenario, options);
    progress.done();
  } else {
    rc = launchProcesses(scenario, cli, out);
  }
  // Segments of participants that did not close (a crash, a SIGKILL) are those that are new
  // and that no live process maps; a concurrent run's segments are mapped by its processes.
  // (`fastdds shm clean` leaves a killed participant's ports whose lock files are gone.)
  std::set<std::string> stale;
  const std::set<std::string> in_use = mappedSharedMemory();
  for (const std::string& s : sharedMemorySegments()) {
    if (segments_before.count(s) == 0 && in_use.count(s) == 0) {
      stale.insert(s);
    }
  }
  if (!stale.empty()) {
    std::fprintf(stderr, "coop launch: removing %zu stale shared-memory segments\n", stale.size());
    for (const std::string& s : stale) {
      std::error_code ignored;  // gone already: nothing to do
      std::filesystem::remove("/dev/shm/" + s, ignored);
    }
  }
  if (rc != 0) {
    return rc;
  }
  std::ifstream in(out + "/summary.json");
  RunResult result{scenario.name, out, nlohmann::json::parse(in)};
  printTable({result});
  if (figures) {
    plot({result});
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"coop: cooperative manipulation with admittance + NTSM control (Wan, Pan, Chen)"};
  app.require_subcommand(1);

  std::vector<std::string> scenarios;
  std::vector<std::string> overrides;
  std::string out;
  bool quiet = false;
  CLI::App* run_cmd = app.add_subcommand(
      "run",
      "Run scenarios in one process (1 kHz control, deterministic, as fast as the machine allows) "
      "and write a run folder per scenario: timeseries.csv, scenario.yaml, summary.json.");
  run_cmd->add_option("scenario", scenarios, "Scenario YAML files (see scenarios/)")
      ->required()
      ->check(CLI::ExistingFile);
  run_cmd->add_option(
      "--out", out,
      "Run folder for one scenario (default results/<name>); with several scenarios, "
      "the folder that holds results/<name> for each (default results)");
  run_cmd
      ->add_option(
          "--set", overrides,
          "Override a scenario value, e.g. --set plant.coulomb_smoothing_rad_s=0.001 "
          "(dotted key path, list elements by index; repeatable; recorded in scenario.yaml)")
      ->allow_extra_args(false);
  run_cmd->add_flag("--quiet", quiet, "No progress line");
  bool figures = false;
  run_cmd->add_flag("--plot", figures,
                    "Draw each run's figures into its folder (scripts/plot_run.py)");

  coop::runtime::NodeCli node;
  std::string launch_out;
  bool in_process = false;
  CLI::App* launch_cmd = app.add_subcommand(
      "launch",
      "Run a scenario distributed over Fast DDS: the simulator, one controller per agent and the "
      "recorder as separate processes on this machine (or as threads of this one with "
      "--in-process); stops them all on Ctrl-C or when one fails.");
  node.add(*launch_cmd);
  launch_cmd->add_option("--out", launch_out, "Run folder (default results/<name>_dds)");
  launch_cmd->add_flag("--plot", figures,
                       "Draw the run's figures into its folder (scripts/plot_run.py)");
  launch_cmd->add_flag("--in-process", in_process,
                       "Every participant as a thread of this process (intraprocess delivery)");

  std::vector<std::string> summary_folders;
  CLI::App* summary_cmd = app.add_subcommand(
      "summary",
      "Print the comparison table of finished run folders (of `coop run` or `coop launch`) from "
      "their summary.json.");
  summary_cmd->add_option("folder", summary_folders, "Run folders")
      ->required()
      ->check(CLI::ExistingDirectory);

  CLI11_PARSE(app, argc, argv);

  if (summary_cmd->parsed()) {
    return coop::runtime::reportErrors("coop", [&] {
      std::vector<RunResult> results;
      for (const std::string& folder : summary_folders) {
        const std::string path = folder + "/summary.json";
        std::ifstream in(path);
        if (!in) {
          throw std::runtime_error(path + ": missing (not a finished run folder)");
        }
        nlohmann::json summary;
        try {
          summary = nlohmann::json::parse(in);
          results.push_back({summary.at("scenario").get<std::string>(), folder, summary});
          tableRow(results.back());  // every value the table needs is there
        } catch (const nlohmann::json::exception& e) {
          throw std::runtime_error(path + ": not a run summary (" + e.what() + ")");
        }
      }
      printTable(results);
    });
  }

  if (launch_cmd->parsed()) {
    coop::runtime::installStopHandlers();
    return coop::runtime::reportErrors("coop", [&] {
      if (launch(node, launch_out, in_process, figures) != 0) {
        throw std::runtime_error("the distributed run did not complete");
      }
    });
  }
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
    if (figures) {
      plot(results);
    }
  } catch (const coop::ConfigError& e) {
    std::cerr << "coop: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "coop: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
