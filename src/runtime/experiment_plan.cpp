#include "coop/runtime/experiment_plan.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "coop/core/parameter/rule.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {
namespace {

namespace fs = std::filesystem;

const char* const kTopicPrefix = "coop_exp";
// What any child gets between SIGTERM and SIGKILL when this program stops it for good.
// stress-ng ends by itself this long after the run should have: a bound on its life should
// this program be killed too hard to stop it (it also gets SIGTERM when this program dies).
constexpr double kLoadTimeoutMarginS = 60.0;
// cyclictest measures for the run's length and this much more: the launch's discovery comes
// first, so the floor covers the whole run. The runner stops it when the launch ends.
constexpr double kCyclictestMarginS = 5.0;
// cyclictest's histogram in 1 us buckets: 5 ms is ten control periods at 2 kHz; a wake-up later
// than that is counted as an overflow and its quantile reported as a lower bound.
const char* const kCyclictestBuckets = "5000";
const char* const kBaselineBuild = "baseline";
// A launch may take this long beyond its run: discovery (20 s at most, the launcher's default),
// start-up and writing the run folder. Past it the run is taken for hung.
constexpr double kLaunchSlackS = 60.0;
// Lockstep runs on simulated time, as fast as the machine allows: many times real time in one
// process, a few times over DDS, below it only for many arms on few cores. This bounds that.
constexpr double kLockstepSlowdown = 10.0;
// ---- numbers and command lines ------------------------------------------------------------

// The shortest text that reads back as the same double, so a command says "0.1" where the file
// did, not "0.10000000000000001".
std::string shortestNumber(double value) {
  return parameter::shortestText(value);
}

std::string shellQuoted(const std::string& arg) {
  const char* plain = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_./=:,+-@%";
  if (!arg.empty() && arg.find_first_not_of(plain) == std::string::npos) {
    return arg;
  }
  std::string quoted = "'";
  for (const char ch : arg) {
    quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  }
  return quoted + "'";
}

// The scenario edits that make a cell's system, which its lockstep reference shares: the run
// length, the variant's own edits and the control rate.
std::vector<std::string> systemOverrides(const Experiment& e, const ExperimentCell& cell) {
  std::vector<std::string> overrides{"timing.duration_s=" + shortestNumber(e.duration_s)};
  overrides.insert(overrides.end(), cell.overrides.begin(), cell.overrides.end());
  if (cell.conditions.control_rate_hz > 0.0) {
    overrides.push_back("timing.control_rate_hz=" +
                        shortestNumber(cell.conditions.control_rate_hz));
  }
  return overrides;
}

// The scenario edits of a cell, in the order they apply: the system's, then the conditions that
// are real-time scenario values.
std::vector<std::string> scenarioOverrides(const Experiment& e, const ExperimentCell& cell) {
  std::vector<std::string> overrides = systemOverrides(e, cell);
  const ExperimentConditions& c = cell.conditions;
  if (c.sensor_rate_hz > 0.0) {
    overrides.push_back("realtime.sensor_rate_hz=" + shortestNumber(c.sensor_rate_hz));
  }
  if (c.delay_mean_s > 0.0) {
    overrides.push_back("realtime.injected_delay.mean_s=" + shortestNumber(c.delay_mean_s));
    overrides.push_back("realtime.injected_delay.amplitude_s=" +
                        shortestNumber(c.delay_amplitude_s));
  }
  return overrides;
}

// The cell's QoS changes as `coop launch` applies them to its profile set.
// True when some cell drops messages: then every UDP cell runs over the test transport, its
// 0 % cells included, so the loss is the only difference between them.
bool dropsMessages(const Experiment& e) {
  return std::any_of(e.cells.begin(), e.cells.end(),
                     [](const ExperimentCell& c) { return c.conditions.loss_percent > 0; });
}

dds::QosOverride qosOf(const ExperimentConditions& c, bool lossy_experiment) {
  dds::QosOverride q;
  q.transport = c.transport;
  // Only the test UDP transport drops; a loss cell without a transport runs over it (the
  // experiment file has checked that its profile set is a UDP one).
  if (c.loss_percent > 0 && q.transport.empty()) {
    q.transport = dds::transportName(dds::Transport::kUdpLoopback);
  }
  q.reliability = c.reliability;
  q.history_depth = c.history_depth;
  q.deadline_s = 1e-3 * c.deadline_ms;
  q.drop_data_percent =
      c.loss_percent > 0 ||
              (lossy_experiment && q.transport == dds::transportName(dds::Transport::kUdpLoopback))
          ? c.loss_percent
          : -1;
  return q;
}

void appendQosArguments(const ExperimentConditions& c, bool lossy_experiment,
                        std::vector<std::string>& a) {
  const dds::QosOverride q = qosOf(c, lossy_experiment);
  // Intraprocess delivery needs every participant in one process.
  if (q.transport == dds::transportName(dds::Transport::kIntraprocess)) {
    a.push_back("--in-process");
  }
  // The flags are the rows' (dds::qosParameterRows), as `coop launch` declares them.
  auto add = [&a](dds::QosParameter id, const std::string& value) {
    a.insert(a.end(), {dds::qosParameterRow(id).flag, value});
  };
  if (!q.transport.empty()) {
    add(dds::QosParameter::kTransport, q.transport);
  }
  if (!q.reliability.empty()) {
    add(dds::QosParameter::kReliability, q.reliability);
  }
  if (q.history_depth > 0) {
    add(dds::QosParameter::kHistoryDepth, std::to_string(q.history_depth));
  }
  if (c.deadline_ms > 0.0) {
    add(dds::QosParameter::kDeadline, shortestNumber(c.deadline_ms));
  }
  if (q.drop_data_percent >= 0) {
    add(dds::QosParameter::kDropPercent, std::to_string(q.drop_data_percent));
  }
}

// The `coop launch` of a cell, without the run folder (--out) that each repeat adds.
std::vector<std::string> launchCommand(const Experiment& e, const ExperimentCell& cell,
                                       const ExperimentRunOptions& o, const Build& build) {
  std::vector<std::string> a{build.coop, "launch", absolutePath(cell.scenario_file), "--mode",
                             cell.conditions.mode};
  for (const std::string& edit : scenarioOverrides(e, cell)) {
    a.insert(a.end(), {"--set", edit});
  }
  a.insert(a.end(), {"--profile", cell.profile});
  if (!e.profiles_file.empty()) {
    a.insert(a.end(), {"--profiles", absolutePath(e.profiles_file)});
  }
  a.insert(a.end(), {"--domain", std::to_string(o.domain), "--topic-prefix", kTopicPrefix});
  appendQosArguments(cell.conditions, dropsMessages(e), a);
  return a;
}

bool onPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + program;
    if (access(candidate.c_str(), X_OK) == 0) {
      return true;
    }
  }
  return false;
}

// ---- the plan -----------------------------------------------------------------------------

// What the plan takes from a cell's scenario once its edits apply.
struct CellScenario {
  std::string name;
  int simulator_priority = 0;
  double control_rate_hz = 0.0;
};

// A program the cells need beside their runs, looked for before the first run.
void requireTool(const std::string& program, const std::string& why, const std::string& package) {
  if (!onPath(program)) {
    throw std::runtime_error(why + " needs " + program +
                             ", which is not installed: apt-get install " + package);
  }
}

void requireCellTools(const Experiment& e, const ExperimentCell& cell) {
  if (!experimentLoad(cell.conditions.load).stress_ng.empty()) {
    requireTool("stress-ng",
                "cell " + cell.id + " of " + e.file + " (load: " + cell.conditions.load + ")",
                "stress-ng");
  }
  if (e.cyclictest && cell.conditions.mode == modeName(Mode::kRealTime)) {
    requireTool("cyclictest", e.file + " (cyclictest: true)", "rt-tests");
  }
}

// Loads every cell's scenario with the cell's edits and its profile set with the cell's QoS
// changes, so that a bad cell fails the experiment before its first run.
std::vector<CellScenario> checkCells(const Experiment& e, const ExperimentRunOptions& o) {
  std::vector<CellScenario> scenarios;
  const std::string profiles_file =
      dds::resolveProfileFile(e.profiles_file, o.default_profiles_file);
  for (const ExperimentCell& cell : e.cells) {
    const std::string in_cell = " (cell " + cell.id + " of " + e.file + ")";
    try {
      const Scenario s = loadScenario(cell.scenario_file, scenarioOverrides(e, cell));
      scenarios.push_back({s.name, s.realtime.simulator_priority, s.control_rate_hz});
    } catch (const ConfigError& error) {
      throw ConfigError(error.what() + in_cell);
    }
    try {
      const dds::ProfileSelection selection(profiles_file, cell.profile,
                                            qosOf(cell.conditions, dropsMessages(e)));
      dds::checkQosOverride(selection.overrides);
      dds::loadProfileSet(selection);
      if (cell.conditions.mode == modeName(Mode::kLockstep)) {
        Options lockstep;  // what `coop launch` would refuse at its start
        lockstep.profiles = selection;
        lockstep.mode = Mode::kLockstep;
        recorderWindow(lockstep);
      }
    } catch (const dds::ProfileError& error) {
      throw dds::ProfileError(error.what() + in_cell);
    } catch (const RuntimeError& error) {
      throw dds::ProfileError(error.what() + in_cell);
    }
    requireCellTools(e, cell);
  }
  return scenarios;
}

// Baselines are kept per scenario name: two files that share one would share a folder.
void checkBaselineNames(const std::vector<CellPlan>& cells) {
  std::map<std::string, std::string> file_of;
  for (const CellPlan& c : cells) {
    const auto [at, added] = file_of.emplace(c.scenario_name, c.cell->scenario_file);
    if (!added && at->second != c.cell->scenario_file) {
      throw ConfigError(c.cell->scenario_file + ": name: " + c.scenario_name +
                        " is also the name of " + at->second +
                        "; the lockstep baselines are kept by name (baselines/" + c.scenario_name +
                        "), so scenarios of one experiment need distinct names");
    }
  }
}

// A cell's lockstep reference: its scenario with its variant's overrides and its control rate
// (either changes the system, so the base scenario would not be the same one), on the cell's
// build.
std::string baselineName(const CellPlan& c) {
  std::string name = c.scenario_name;
  const ExperimentConditions& conditions = c.cell->conditions;
  if (!conditions.variant.empty()) {
    name += "-" + conditions.variant;
  }
  if (conditions.control_rate_hz > 0.0) {
    name += "-" + shortestNumber(conditions.control_rate_hz) + "hz";
  }
  if (c.build.name == kBaselineBuild) {
    name += "-build=" + c.build.name;
  }
  return name;
}

std::vector<RunPlan> planBaselines(const Experiment& e, const std::vector<CellPlan>& cells,
                                   const ExperimentRunOptions& o) {
  std::vector<RunPlan> baselines;
  std::set<std::string> planned;
  for (const CellPlan& c : cells) {
    const std::string& name = c.baseline;
    if (!planned.insert(name).second) {
      continue;
    }
    RunPlan b;
    b.label = "baseline " + name + " (lockstep reference)";
    b.folder = o.out_dir + "/baselines/" + name;
    b.log_file = b.folder + "/run.log";
    // In one process a lockstep run is bit-identical to lockstep over DDS, and much faster.
    b.command = {c.build.coop, "run", absolutePath(c.cell->scenario_file)};
    for (const std::string& edit : systemOverrides(e, *c.cell)) {
      b.command.insert(b.command.end(), {"--set", edit});
    }
    b.command.insert(b.command.end(), {"--out", b.folder, "--quiet"});
    b.timeout_s = kLockstepSlowdown * e.duration_s + kLaunchSlackS;
    b.program_is_identity = c.build.name == kBaselineBuild;
    baselines.push_back(std::move(b));
  }
  return baselines;
}

// cyclictest at the simulator's priority and the control period, for the run's length: the
// floor of this machine under the cell's load, measured while the run goes on.
std::vector<std::string> cyclictestCommand(const Experiment& e, const CellPlan& c) {
  if (!e.cyclictest || c.cell->conditions.mode != modeName(Mode::kRealTime)) {
    return {};
  }
  const long interval_us = std::lround(1e6 / c.control_rate_hz);
  const double seconds = std::ceil(e.duration_s + kCyclictestMarginS);
  return {"cyclictest", "-m",
          "-q",         "--policy=fifo",
          "-p",         std::to_string(c.simulator_priority),
          "-i",         std::to_string(interval_us),
          "-D",         shortestNumber(seconds) + "s",
          "-h",         kCyclictestBuckets};
}

// Repeat after repeat, each over every cell; the builds of a cell are neighbours in `cells`.
std::vector<RunPlan> planRuns(const Experiment& e, const std::vector<CellPlan>& cells,
                              const ExperimentRunOptions& o) {
  std::vector<RunPlan> runs;
  const std::size_t total = cells.size() * static_cast<std::size_t>(e.repeats);
  for (int r = 1; r <= e.repeats; ++r) {
    for (const CellPlan& c : cells) {
      RunPlan run;
      run.label = "run " + std::to_string(runs.size() + 1) + " of " + std::to_string(total) + " (" +
                  c.id + ", repeat " + std::to_string(r) + " of " + std::to_string(e.repeats) + ")";
      run.cell_id = c.id;
      run.folder = o.out_dir + "/cells/" + c.id + "/rep" + std::to_string(r);
      run.log_file = run.folder + "/launch.log";
      run.command = c.command;
      run.command.insert(run.command.end(), {"--out", run.folder});
      run.load = c.cell->conditions.load;
      run.cyclictest = cyclictestCommand(e, c);
      const bool realtime = c.cell->conditions.mode == modeName(Mode::kRealTime);
      run.timeout_s = (realtime ? 1.0 : kLockstepSlowdown) * e.duration_s + kLaunchSlackS;
      run.program_is_identity = c.build.name == kBaselineBuild;
      runs.push_back(std::move(run));
    }
  }
  return runs;
}

std::vector<Build> buildsOf(const ExperimentRunOptions& o) {
  std::vector<Build> builds{{"new", o.coop_binary}};
  if (!o.baseline_binary.empty()) {
    builds.push_back({kBaselineBuild, o.baseline_binary});
  }
  return builds;
}

}  // namespace

// ---- what experiment.cpp uses (experiment_plan.hpp) ----------------------------------------

std::string commandLine(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& arg : argv) {
    line += (line.empty() ? "" : " ") + shellQuoted(arg);
  }
  return line;
}

// Commands name files by absolute path: a run.json's command reproduces its run from anywhere.
std::string absolutePath(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

std::vector<std::string> loadCommand(const std::string& load, double duration_s,
                                     const std::string& temp_dir) {
  const std::vector<std::string>& workers = experimentLoad(load).stress_ng;
  if (workers.empty()) {
    return {};
  }
  std::vector<std::string> command{"stress-ng"};
  command.insert(command.end(), workers.begin(), workers.end());
  const double timeout_s = duration_s + kLoadTimeoutMarginS;
  command.insert(command.end(), {"--temp-path", temp_dir, "--timeout",
                                 shortestNumber(std::ceil(timeout_s)) + "s", "--quiet"});
  return command;
}

Plan makePlan(const Experiment& e, const ExperimentRunOptions& o) {
  const std::vector<CellScenario> scenarios = checkCells(e, o);
  Plan plan;
  plan.builds = buildsOf(o);
  for (std::size_t k = 0; k < e.cells.size(); ++k) {
    for (const Build& build : plan.builds) {
      CellPlan c{&e.cells[k],
                 build,
                 e.cells[k].id,
                 e.cells[k].varied,
                 scenarios[k].name,
                 "",  // baseline: named below, once the cell's id and build are known
                 scenarios[k].simulator_priority,
                 scenarios[k].control_rate_hz,
                 launchCommand(e, e.cells[k], o, build)};
      if (plan.builds.size() > 1) {
        c.varied.insert(c.varied.begin(), {"build", build.name});
        c.id += build.name == kBaselineBuild ? "-build=" + build.name : "";
      }
      c.baseline = baselineName(c);
      plan.cells.push_back(std::move(c));
    }
  }
  checkBaselineNames(plan.cells);
  plan.baselines = planBaselines(e, plan.cells, o);
  plan.runs = planRuns(e, plan.cells, o);
  return plan;
}

}  // namespace coop::runtime
