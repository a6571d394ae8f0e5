#include "coop/runtime/experiment.hpp"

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

#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* const kTopicPrefix = "coop_exp";
const char* const kPython = "/usr/bin/python3";  // Debian's, which has numpy and matplotlib
// A launch's start-up (discovery) and shut-down beyond its run time: the time-left estimate
// before the first run has ended.
constexpr double kLaunchOverheadS = 3.0;
// `coop launch` gives its nodes 5 s to stop before it kills them; this leaves it room for that.
constexpr double kLaunchStopGraceS = 15.0;
// What any child gets between SIGTERM and SIGKILL when this program stops it for good.
// stress-ng ends by itself this long after the run should have: a bound on its life should
// this program be killed too hard to stop it (it also gets SIGTERM when this program dies).
constexpr double kCpuLoadTimeoutMarginS = 60.0;
// The files scripts/experiment_report.py writes, removed by --fresh with the runs.
const char* const kReportFiles[] = {"report.md",          "report.json",
                                    "latency_cdf.png",    "error_vs_loss.png",
                                    "error_vs_delay.png", "error_vs_sensor_rate.png"};

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// ---- numbers and command lines ------------------------------------------------------------

// The shortest text that reads back as the same double, so a command says "0.1" where the file
// did, not "0.10000000000000001".
std::string shortestNumber(double value) {
  char text[32] = "";
  int precision = 1;
  for (; precision <= 17; ++precision) {
    std::snprintf(text, sizeof(text), "%.*g", precision, value);
    if (std::strtod(text, nullptr) == value) {
      break;
    }
  }
  // At fewer digits than a number's integer part %g switches to "5e+02": keep those digits.
  const double magnitude = std::abs(value);
  if (magnitude >= 1.0 && magnitude < 1e17) {
    const int integer_digits = static_cast<int>(std::floor(std::log10(magnitude))) + 1;
    if (integer_digits > precision) {
      std::snprintf(text, sizeof(text), "%.*g", integer_digits, value);
    }
  }
  return text;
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

// The scenario edits of a cell, in the order they apply: the run length, the variant's own
// edits, then the conditions that are scenario values.
std::vector<std::string> scenarioOverrides(const Experiment& e, const ExperimentCell& cell) {
  std::vector<std::string> overrides{"timing.duration_s=" + shortestNumber(e.duration_s)};
  overrides.insert(overrides.end(), cell.overrides.begin(), cell.overrides.end());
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
  if (!q.transport.empty()) {
    a.insert(a.end(), {"--transport", q.transport});
  }
  if (!q.reliability.empty()) {
    a.insert(a.end(), {"--reliability", q.reliability});
  }
  if (q.history_depth > 0) {
    a.insert(a.end(), {"--history-depth", std::to_string(q.history_depth)});
  }
  if (c.deadline_ms > 0.0) {
    a.insert(a.end(), {"--deadline-ms", shortestNumber(c.deadline_ms)});
  }
  if (q.drop_data_percent >= 0) {
    a.insert(a.end(), {"--drop-percent", std::to_string(q.drop_data_percent)});
  }
}

// The `coop launch` of a cell, without the run folder (--out) that each repeat adds.
std::vector<std::string> launchCommand(const Experiment& e, const ExperimentCell& cell,
                                       const ExperimentRunOptions& o) {
  std::vector<std::string> a{o.coop_binary, "launch", absolutePath(cell.scenario_file), "--mode",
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

std::vector<std::string> cpuLoadCommand(int workers, double duration_s) {
  const double timeout_s = duration_s + kCpuLoadTimeoutMarginS;
  return {"stress-ng",
          "--cpu",
          std::to_string(workers),
          "--timeout",
          shortestNumber(std::ceil(timeout_s)) + "s",
          "--quiet"};
}

// ---- child processes ----------------------------------------------------------------------

struct ChildEnd {
  int exit_code = -1;
  bool interrupted = false;  // a stop request ended it
};

// Waits for a run's child. A stop request is passed on as SIGINT, the child's own Ctrl-C, so a
// launch stops its nodes cleanly; one that has not ended kLaunchStopGraceS later is killed.
ChildEnd awaitChild(ChildProcess& child, const std::atomic<bool>* stop) {
  ChildEnd end;
  Clock::time_point kill_at = Clock::time_point::max();
  while (!child.waitFor(0.05)) {
    if (!end.interrupted && stop != nullptr && stop->load()) {
      end.interrupted = true;
      child.signal(SIGINT);
      kill_at = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(kLaunchStopGraceS));
    }
    if (Clock::now() > kill_at) {
      child.signal(SIGKILL);
    }
  }
  end.exit_code = child.exitCode();
  return end;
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

// ---- files --------------------------------------------------------------------------------

// Written beside and renamed into place: an interrupted write never leaves half a file that a
// resume would read.
void writeFileAtomically(const std::string& path, const std::string& text) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) {
      throw std::runtime_error("cannot write " + partial);
    }
  }
  fs::rename(partial, path);
}

nlohmann::json readJsonOrNull(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    return nullptr;
  }
  nlohmann::json value = nlohmann::json::parse(in, nullptr, false);
  return value.is_discarded() ? nlohmann::json() : value;
}

// ---- the plan -----------------------------------------------------------------------------

struct RunPlan {
  std::string label;    // "run 5 of 12 (c002-loss_percent=5, repeat 2 of 3)"
  std::string cell_id;  // "" for a baseline
  std::string folder;
  std::string log_file;
  std::vector<std::string> command;
  int cpu_load_workers = 0;
};

struct CellPlan {
  const ExperimentCell* cell;
  std::string scenario_name;
  std::vector<std::string> command;  // without --out
};

struct Plan {
  std::vector<CellPlan> cells;
  std::vector<RunPlan> baselines;
  std::vector<RunPlan> runs;  // cells x repeats
};

// What makes two runs the same run: the command without the program's path, the domain and the
// run folder, which may differ between invocations (another build, a moved results folder).
std::vector<std::string> runIdentity(std::vector<std::string> command) {
  if (!command.empty()) {
    command.erase(command.begin());
  }
  for (std::size_t k = 0; k + 1 < command.size(); ++k) {
    if (command[k] == "--domain" || command[k] == "--out") {
      command[k + 1].clear();
    }
  }
  return command;
}

// A done run's wall time; nothing when the run is not done. Done: it ended with exit code 0,
// left its summary.json, and was this same run (an edited experiment file, say a new
// duration, makes it a new one).
std::optional<double> doneWallSeconds(const RunPlan& run) {
  const nlohmann::json info = readJsonOrNull(run.folder + "/run.json");
  if (!info.is_object() || !fs::exists(run.folder + "/summary.json")) {
    return std::nullopt;
  }
  const auto code = info.find("exit_code");
  const auto command = info.find("command");
  if (code == info.end() || !code->is_number_integer() || code->get<int>() != 0 ||
      command == info.end() || !command->is_array()) {
    return std::nullopt;
  }
  std::vector<std::string> recorded;
  for (const auto& arg : *command) {
    if (!arg.is_string()) {
      return std::nullopt;
    }
    recorded.push_back(arg.get<std::string>());
  }
  if (runIdentity(recorded) != runIdentity(run.command)) {
    return std::nullopt;
  }
  const auto wall = info.find("wall_s");
  return wall != info.end() && wall->is_number() ? wall->get<double>() : 0.0;
}

// Loads every cell's scenario with the cell's edits and its profile set with the cell's QoS
// changes, so that a bad cell fails the experiment before its first run. Returns each cell's
// scenario name.
std::vector<std::string> checkCells(const Experiment& e, const ExperimentRunOptions& o) {
  std::vector<std::string> names;
  const std::string profiles_file =
      dds::resolveProfileFile(e.profiles_file, o.default_profiles_file);
  for (const ExperimentCell& cell : e.cells) {
    const std::string in_cell = " (cell " + cell.id + " of " + e.file + ")";
    try {
      names.push_back(loadScenario(cell.scenario_file, scenarioOverrides(e, cell)).name);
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
    if (cell.conditions.cpu_load_workers > 0 && !onPath("stress-ng")) {
      throw std::runtime_error("cell " + cell.id + " of " + e.file +
                               " needs stress-ng (cpu_load_workers: " +
                               std::to_string(cell.conditions.cpu_load_workers) +
                               "), which is not installed: apt-get install stress-ng");
    }
  }
  return names;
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

// A cell's lockstep reference: its scenario with its variant's overrides (a variant changes
// the graph or the gains, so the base scenario would not be the same system).
std::string baselineName(const CellPlan& c) {
  const std::string& variant = c.cell->conditions.variant;
  return variant.empty() ? c.scenario_name : c.scenario_name + "-" + variant;
}

std::vector<RunPlan> planBaselines(const Experiment& e, const std::vector<CellPlan>& cells,
                                   const ExperimentRunOptions& o) {
  std::vector<RunPlan> baselines;
  std::set<std::string> planned;
  for (const CellPlan& c : cells) {
    const std::string name = baselineName(c);
    if (!planned.insert(name).second) {
      continue;
    }
    RunPlan b;
    b.label = "baseline " + name + " (lockstep reference)";
    b.folder = o.out_dir + "/baselines/" + name;
    b.log_file = b.folder + "/run.log";
    // In one process a lockstep run is bit-identical to lockstep over DDS, and much faster.
    b.command = {o.coop_binary, "run", absolutePath(c.cell->scenario_file), "--set",
                 "timing.duration_s=" + shortestNumber(e.duration_s)};
    for (const std::string& override_text : c.cell->overrides) {
      b.command.insert(b.command.end(), {"--set", override_text});
    }
    b.command.insert(b.command.end(), {"--out", b.folder, "--quiet"});
    baselines.push_back(std::move(b));
  }
  return baselines;
}

std::vector<RunPlan> planRuns(const Experiment& e, const std::vector<CellPlan>& cells,
                              const ExperimentRunOptions& o) {
  std::vector<RunPlan> runs;
  const std::size_t total = cells.size() * static_cast<std::size_t>(e.repeats);
  for (const CellPlan& c : cells) {
    for (int r = 1; r <= e.repeats; ++r) {
      RunPlan run;
      run.label = "run " + std::to_string(runs.size() + 1) + " of " + std::to_string(total) + " (" +
                  c.cell->id + ", repeat " + std::to_string(r) + " of " +
                  std::to_string(e.repeats) + ")";
      run.cell_id = c.cell->id;
      run.folder = o.out_dir + "/cells/" + c.cell->id + "/rep" + std::to_string(r);
      run.log_file = run.folder + "/launch.log";
      run.command = c.command;
      run.command.insert(run.command.end(), {"--out", run.folder});
      run.cpu_load_workers = c.cell->conditions.cpu_load_workers;
      runs.push_back(std::move(run));
    }
  }
  return runs;
}

Plan makePlan(const Experiment& e, const ExperimentRunOptions& o) {
  const std::vector<std::string> names = checkCells(e, o);
  Plan plan;
  for (std::size_t k = 0; k < e.cells.size(); ++k) {
    plan.cells.push_back({&e.cells[k], names[k], launchCommand(e, e.cells[k], o)});
  }
  checkBaselineNames(plan.cells);
  plan.baselines = planBaselines(e, plan.cells, o);
  plan.runs = planRuns(e, plan.cells, o);
  return plan;
}

// ---- experiment.json ----------------------------------------------------------------------

nlohmann::json conditionsJson(const ExperimentConditions& c) {
  return {{"mode", c.mode},
          {"transport", c.transport},
          {"reliability", c.reliability},
          {"history_depth", c.history_depth},
          {"deadline_ms", c.deadline_ms},
          {"sensor_rate_hz", c.sensor_rate_hz},
          {"loss_percent", c.loss_percent},
          {"delay_mean_s", c.delay_mean_s},
          {"delay_amplitude_s", c.delay_amplitude_s},
          {"cpu_load_workers", c.cpu_load_workers},
          {"variant", c.variant}};
}

nlohmann::json experimentJson(const Experiment& e, const Plan& plan) {
  nlohmann::json cells = nlohmann::json::array();
  for (const CellPlan& c : plan.cells) {
    nlohmann::json varied = nlohmann::json::array();
    for (const auto& [key, value] : c.cell->varied) {
      varied.push_back({key, value});
    }
    cells.push_back({{"id", c.cell->id},
                     {"scenario_file", absolutePath(c.cell->scenario_file)},
                     {"scenario_name", c.scenario_name},
                     {"baseline", baselineName(c)},
                     {"profile", c.cell->profile},
                     {"conditions", conditionsJson(c.cell->conditions)},
                     {"overrides", c.cell->overrides},
                     {"varied", varied},
                     {"command", c.command}});
  }
  return {{"name", e.name},
          {"description", e.description},
          {"file", absolutePath(e.file)},
          {"duration_s", e.duration_s},
          {"repeats", e.repeats},
          {"cells", cells}};
}

// --fresh: the runs, the baselines and the report go; nothing else of the folder is touched.
void removeEarlierResults(const std::string& out_dir) {
  fs::remove_all(out_dir + "/cells");
  fs::remove_all(out_dir + "/baselines");
  for (const char* file : kReportFiles) {
    fs::remove(out_dir + "/" + file);
  }
}

void writeExperimentFiles(const Experiment& e, const Plan& plan, const std::string& out_dir) {
  fs::create_directories(out_dir);
  fs::copy_file(e.file, out_dir + "/experiment.yaml", fs::copy_options::overwrite_existing);
  writeFileAtomically(out_dir + "/experiment.json", experimentJson(e, plan).dump(2) + "\n");
}

// ---- running ------------------------------------------------------------------------------

std::string durationText(double seconds) {
  char text[32];
  if (seconds < 90.0) {
    std::snprintf(text, sizeof(text), "%.0f s", seconds);
  } else if (seconds < 90.0 * 60.0) {
    std::snprintf(text, sizeof(text), "%.1f min", seconds / 60.0);
  } else {
    std::snprintf(text, sizeof(text), "%.1f h", seconds / 3600.0);
  }
  return text;
}

enum class RunOutcome { kOk, kFailed, kInterrupted };

struct RunEnd {
  RunOutcome outcome = RunOutcome::kFailed;
  int exit_code = -1;
  double wall_s = 0.0;
};

void printDryRun(const Experiment& e, const Plan& plan, bool fresh) {
  std::printf(
      "# coop experiment %s: %zu lockstep baseline(s), then %zu cell(s) x %d repeat(s) = "
      "%zu run(s); dry run, nothing is run\n",
      e.name.c_str(), plan.baselines.size(), plan.cells.size(), e.repeats, plan.runs.size());
  for (const std::vector<RunPlan>* runs : {&plan.baselines, &plan.runs}) {
    for (const RunPlan& run : *runs) {
      std::vector<std::string> notes;
      if (run.cpu_load_workers > 0) {
        notes.push_back("beside: " +
                        commandLine(cpuLoadCommand(run.cpu_load_workers, e.duration_s)));
      }
      if (!fresh && doneWallSeconds(run).has_value()) {
        notes.push_back("done already, would be skipped");
      }
      std::string line = commandLine(run.command);
      for (std::size_t k = 0; k < notes.size(); ++k) {
        line += (k == 0 ? "  # " : "; ") + notes[k];
      }
      std::printf("%s\n", line.c_str());
    }
  }
}

class ExperimentRunner {
 public:
  ExperimentRunner(const Experiment& e, const ExperimentRunOptions& o, const Plan& plan)
      : e_(e), o_(o), plan_(plan) {}

  int run();

 private:
  void progress(const std::string& text) const;
  std::vector<bool> findDone(const std::vector<RunPlan>& runs, bool cell_runs);
  bool runAll(const std::vector<RunPlan>& runs, const std::vector<bool>& done, bool cell_runs);
  RunEnd execute(const RunPlan& run) const;
  std::unique_ptr<ChildProcess> startCpuLoad(const RunPlan& run) const;
  void writeRunJson(const RunPlan& run, const RunEnd& end) const;
  void noteEnd(const RunPlan& run, const RunEnd& end, bool cell_run);
  double secondsLeft(std::size_t runs_left) const;
  bool stopRequested() const { return o_.stop != nullptr && o_.stop->load(); }
  int finish();

  const Experiment& e_;
  const ExperimentRunOptions& o_;
  const Plan& plan_;
  std::string prefix_ = "coop experiment " + e_.name + ": ";
  std::size_t runs_ok_ = 0;           // cell runs done, by this invocation and earlier ones
  std::size_t runs_done_before_ = 0;  // of them, before
  double wall_sum_s_ = 0.0;           // of the cell runs that have ended, for the estimate
  std::size_t walls_known_ = 0;
  std::vector<std::string> failures_;
};

void ExperimentRunner::progress(const std::string& text) const {
  if (!o_.quiet) {
    std::fputs(text.c_str(), stderr);
    std::fflush(stderr);
  }
}

std::vector<bool> ExperimentRunner::findDone(const std::vector<RunPlan>& runs, bool cell_runs) {
  std::vector<bool> done;
  for (const RunPlan& run : runs) {
    const std::optional<double> wall_s = doneWallSeconds(run);
    done.push_back(wall_s.has_value());
    if (cell_runs && wall_s.has_value()) {
      ++runs_ok_;
      ++runs_done_before_;
      wall_sum_s_ += *wall_s;
      ++walls_known_;
    }
  }
  return done;
}

double ExperimentRunner::secondsLeft(std::size_t runs_left) const {
  const double per_run_s = walls_known_ > 0 ? wall_sum_s_ / static_cast<double>(walls_known_)
                                            : e_.duration_s + kLaunchOverheadS;
  return static_cast<double>(runs_left) * per_run_s;
}

std::unique_ptr<ChildProcess> ExperimentRunner::startCpuLoad(const RunPlan& run) const {
  if (run.cpu_load_workers <= 0) {
    return nullptr;
  }
  try {
    return std::make_unique<ChildProcess>(cpuLoadCommand(run.cpu_load_workers, e_.duration_s),
                                          ChildOptions{"/dev/null", true});
  } catch (const SpawnError& error) {
    throw std::runtime_error("cell " + run.cell_id + " runs beside stress-ng (cpu_load_workers: " +
                             std::to_string(run.cpu_load_workers) + "), but " + error.what() +
                             "; install it: apt-get install stress-ng");
  }
}

void ExperimentRunner::writeRunJson(const RunPlan& run, const RunEnd& end) const {
  const nlohmann::json info = {
      {"exit_code", end.exit_code}, {"wall_s", end.wall_s}, {"command", run.command}};
  writeFileAtomically(run.folder + "/run.json", info.dump(2) + "\n");
}

// One run from an empty folder. An interrupted run writes no run.json: it is not done, and a
// resume runs it again.
RunEnd ExperimentRunner::execute(const RunPlan& run) const {
  fs::remove_all(run.folder);
  fs::create_directories(run.folder);
  const Clock::time_point start = Clock::now();
  std::unique_ptr<ChildProcess> cpu_load = startCpuLoad(run);
  ChildProcess child(run.command, ChildOptions{run.log_file, true});
  const ChildEnd child_end = awaitChild(child, o_.stop);
  cpu_load.reset();  // the load is part of this run only
  RunEnd end{RunOutcome::kFailed, child_end.exit_code, secondsSince(start)};
  if (child_end.interrupted) {
    end.outcome = RunOutcome::kInterrupted;
    return end;
  }
  writeRunJson(run, end);
  if (end.exit_code == 0 && fs::exists(run.folder + "/summary.json")) {
    end.outcome = RunOutcome::kOk;
  }
  return end;
}

void ExperimentRunner::noteEnd(const RunPlan& run, const RunEnd& end, bool cell_run) {
  if (cell_run) {
    wall_sum_s_ += end.wall_s;
    ++walls_known_;
  }
  char text[64];
  if (end.outcome == RunOutcome::kOk) {
    runs_ok_ += cell_run ? 1 : 0;
    std::snprintf(text, sizeof(text), " ok %.1f s\n", end.wall_s);
    progress(text);
    return;
  }
  const std::string why =
      end.exit_code == 0 ? "exit 0 but no summary.json" : "exit " + std::to_string(end.exit_code);
  const std::string failure = "FAILED (" + why + ", see " + run.log_file + ")";
  failures_.push_back(run.label + " " + failure);
  if (o_.quiet) {
    std::fprintf(stderr, "%s%s %s\n", prefix_.c_str(), run.label.c_str(), failure.c_str());
  } else {
    progress(" " + failure + "\n");
  }
}

// Runs what is not done; false when a stop request ended it.
bool ExperimentRunner::runAll(const std::vector<RunPlan>& runs, const std::vector<bool>& done,
                              bool cell_runs) {
  std::size_t left = 0;
  for (const bool d : done) {
    left += d ? 0 : 1;
  }
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (done[k]) {
      continue;
    }
    if (stopRequested()) {
      return false;
    }
    const std::string estimate = cell_runs ? ", ~" + durationText(secondsLeft(left)) + " left" : "";
    progress(prefix_ + runs[k].label + estimate + " ...");
    const RunEnd end = execute(runs[k]);
    if (end.outcome == RunOutcome::kInterrupted) {
      progress(" interrupted\n");
      return false;
    }
    --left;
    noteEnd(runs[k], end, cell_runs);
  }
  return !stopRequested();
}

int ExperimentRunner::finish() {
  const std::size_t failed = failures_.size();  // the baselines' failures among them
  progress(prefix_ + std::to_string(plan_.runs.size()) + " runs: " + std::to_string(runs_ok_) +
           " ok (" + std::to_string(runs_done_before_) + " done before), " +
           std::to_string(failed) + " failed; results in " + o_.out_dir + "\n");
  // Quiet runs have named each failure as it happened; otherwise they scrolled by.
  if (!failures_.empty() && !o_.quiet) {
    std::fprintf(stderr, "%s%zu failed:\n", prefix_.c_str(), failures_.size());
    for (const std::string& f : failures_) {
      std::fprintf(stderr, "  %s\n", f.c_str());
    }
  }
  if (!o_.no_report) {
    const std::string report = writeExperimentReport(o_.out_dir, o_.report_script);
    std::printf("report: %s\n", report.c_str());
  }
  return failures_.empty() ? 0 : 1;
}

int ExperimentRunner::run() {
  const std::vector<bool> baselines_done = findDone(plan_.baselines, false);
  const std::vector<bool> runs_done = findDone(plan_.runs, true);
  std::size_t baselines_done_count = 0;
  for (const bool d : baselines_done) {
    baselines_done_count += d ? 1 : 0;
  }
  if (runs_done_before_ > 0 || baselines_done_count > 0) {
    progress(prefix_ + "resuming: " + std::to_string(runs_done_before_) + " of " +
             std::to_string(plan_.runs.size()) + " runs and " +
             std::to_string(baselines_done_count) + " of " +
             std::to_string(plan_.baselines.size()) +
             " baselines done already, skipped (--fresh starts over)\n");
  }
  if (!runAll(plan_.baselines, baselines_done, false) || !runAll(plan_.runs, runs_done, true)) {
    std::fprintf(stderr, "%sinterrupted; rerun the same command to resume (%zu runs done)\n",
                 prefix_.c_str(), runs_ok_);
    return kExperimentInterrupted;
  }
  return finish();
}

}  // namespace

int runExperiment(const Experiment& experiment, const ExperimentRunOptions& given) {
  ExperimentRunOptions options = given;
  if (options.out_dir.empty()) {
    options.out_dir = "results/experiments/" + experiment.name;
  }
  options.out_dir = absolutePath(options.out_dir);
  if (options.coop_binary.empty()) {
    options.coop_binary = fs::read_symlink("/proc/self/exe").string();
  }
  const Plan plan = makePlan(experiment, options);
  if (options.dry_run) {
    printDryRun(experiment, plan, options.fresh);
    return 0;
  }
  if (options.fresh) {
    removeEarlierResults(options.out_dir);
  }
  writeExperimentFiles(experiment, plan, options.out_dir);
  return ExperimentRunner(experiment, options, plan).run();
}

std::string writeExperimentReport(const std::string& results_dir,
                                  const std::string& report_script) {
  const std::string experiment_json = results_dir + "/experiment.json";
  if (!fs::is_regular_file(experiment_json)) {
    throw ConfigError(experiment_json + ": missing (not a `coop experiment` results folder)");
  }
  // The script prints only the report's path, which the caller prints; its errors go to stderr.
  const int exit_code = runToEnd({kPython, report_script, results_dir}, {"/dev/null"});
  if (exit_code != 0) {
    throw std::runtime_error(report_script + " failed on " + results_dir + " (exit " +
                             std::to_string(exit_code) + "; its message is above)");
  }
  return results_dir + "/report.md";
}

}  // namespace coop::runtime
