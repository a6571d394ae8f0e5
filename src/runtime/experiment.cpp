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
#include "coop/runtime/experiment_plan.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const char* const kPython = "/usr/bin/python3";  // Debian's, which has numpy and matplotlib
// A launch's start-up (discovery) and shut-down beyond its run time: the time-left estimate
// before the first run has ended.
constexpr double kLaunchOverheadS = 3.0;
// `coop launch` gives its nodes 5 s to stop before it kills them; this leaves it room for that.
constexpr double kLaunchStopGraceS = 15.0;
// cyclictest prints its histogram and stops within moments of a SIGINT; past this it is killed.
constexpr double kCyclictestEndS = 10.0;
// stress-ng's workers start before the run does, so the load covers the launch's discovery.
constexpr double kLoadWarmUpS = 1.0;
// The programs `coop launch` starts from its own folder.
const char* const kSiblings[] = {"coop_simulator", "coop_agent", "coop_recorder"};

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// ---- child processes ----------------------------------------------------------------------

struct ChildEnd {
  int exit_code = -1;
  bool interrupted = false;  // a stop request ended it
  bool timed_out = false;    // it outlived its bound and was stopped
};

Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// Waits for a run's child. A stop request, or the child outliving timeout_s, is passed on as
// SIGINT, the child's own Ctrl-C, so a launch stops its nodes cleanly; one that has not ended
// kLaunchStopGraceS later is killed.
ChildEnd awaitChild(ChildProcess& child, const std::atomic<bool>* stop, double timeout_s) {
  ChildEnd end;
  const Clock::time_point deadline = after(timeout_s);
  Clock::time_point kill_at = Clock::time_point::max();
  while (!child.waitFor(0.05)) {
    const bool stopping = end.interrupted || end.timed_out;
    if (!stopping && stop != nullptr && stop->load()) {
      end.interrupted = true;
    } else if (!stopping && Clock::now() > deadline) {
      end.timed_out = true;
    }
    if (!stopping && (end.interrupted || end.timed_out)) {
      child.signal(SIGINT);
      kill_at = after(kLaunchStopGraceS);
    }
    if (Clock::now() > kill_at) {
      child.signal(SIGKILL);
    }
  }
  end.exit_code = child.exitCode();
  return end;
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
  std::string error;  // why a run failed before or beside its child's exit code
  int exit_code = -1;
  int cyclictest_exit_code = -1;
  double wall_s = 0.0;
};

void printDryRun(const Experiment& e, const Plan& plan, const ExperimentRunOptions& o) {
  std::printf(
      "# coop experiment %s: %zu lockstep baseline(s), then %zu cell(s) x %d repeat(s) = "
      "%zu run(s); dry run, nothing is run\n",
      e.name.c_str(), plan.baselines.size(), plan.cells.size(), e.repeats, plan.runs.size());
  for (const std::vector<RunPlan>* runs : {&plan.baselines, &plan.runs}) {
    for (const RunPlan& run : *runs) {
      std::vector<std::string> notes;
      const std::vector<std::string> load = loadCommand(run.load, e.duration_s, o.out_dir);
      for (const std::vector<std::string>* beside : {&load, &run.cyclictest}) {
        if (!beside->empty()) {
          notes.push_back("beside: " + commandLine(*beside));
        }
      }
      if (!o.fresh && doneWallSeconds(run).has_value()) {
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
  std::unique_ptr<ChildProcess> startLoad(const RunPlan& run) const;
  std::unique_ptr<ChildProcess> startCyclictest(const RunPlan& run) const;
  int endCyclictest(std::unique_ptr<ChildProcess> cyclictest) const;
  RunEnd runChild(const RunPlan& run, ChildProcess* load) const;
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

std::unique_ptr<ChildProcess> ExperimentRunner::startLoad(const RunPlan& run) const {
  const std::vector<std::string> command = loadCommand(run.load, e_.duration_s, o_.out_dir);
  if (command.empty()) {
    return nullptr;
  }
  try {
    return std::make_unique<ChildProcess>(command, ChildOptions{run.folder + "/load.log", true});
  } catch (const SpawnError& error) {
    throw std::runtime_error("cell " + run.cell_id + " runs beside stress-ng (load: " + run.load +
                             "), but " + error.what() + "; install it: apt-get install stress-ng");
  }
}

std::unique_ptr<ChildProcess> ExperimentRunner::startCyclictest(const RunPlan& run) const {
  if (run.cyclictest.empty()) {
    return nullptr;
  }
  try {
    return std::make_unique<ChildProcess>(run.cyclictest,
                                          ChildOptions{run.folder + "/cyclictest.txt", true});
  } catch (const SpawnError& error) {
    throw std::runtime_error(e_.file + " asks for cyclictest beside every real-time run, but " +
                             error.what() + "; install it: apt-get install rt-tests");
  }
}

// After the launch: SIGINT makes cyclictest print its histogram of what it measured and stop.
// Returns its exit code, -1 when there was none.
int ExperimentRunner::endCyclictest(std::unique_ptr<ChildProcess> cyclictest) const {
  if (cyclictest == nullptr) {
    return -1;
  }
  cyclictest->signal(SIGINT);
  if (!cyclictest->waitFor(kCyclictestEndS)) {
    cyclictest->signal(SIGKILL);
    cyclictest->wait();
  }
  return cyclictest->exitCode();
}

void ExperimentRunner::writeRunJson(const RunPlan& run, const RunEnd& end) const {
  nlohmann::json info = {
      {"exit_code", end.exit_code}, {"wall_s", end.wall_s}, {"command", run.command}};
  if (!end.error.empty()) {
    info["error"] = end.error;
  }
  if (!run.cyclictest.empty()) {
    info["cyclictest_exit_code"] = end.cyclictest_exit_code;
  }
  writeFileAtomically(run.folder + "/run.json", info.dump(2) + "\n");
}

// The run's child with cyclictest beside it, once its load (if any) has spun up.
RunEnd ExperimentRunner::runChild(const RunPlan& run, ChildProcess* load) const {
  const Clock::time_point start = Clock::now();
  RunEnd end;
  // The workers spin up before the launch's discovery starts; one that exits at once (a bad
  // argument, no room for its files) would leave the cell idle under a load's name.
  if (load != nullptr && load->waitFor(kLoadWarmUpS)) {
    end.error =
        "stress-ng exited at once (" + load->describeEnd() + ", see " + run.folder + "/load.log)";
    return end;
  }
  ChildProcess child(run.command, ChildOptions{run.log_file, true});
  std::unique_ptr<ChildProcess> cyclictest = startCyclictest(run);
  const ChildEnd child_end = awaitChild(child, o_.stop, run.timeout_s);
  end.cyclictest_exit_code = endCyclictest(std::move(cyclictest));
  end.exit_code = child_end.exit_code;
  end.wall_s = secondsSince(start);
  if (child_end.interrupted) {
    end.outcome = RunOutcome::kInterrupted;
  } else if (child_end.timed_out) {
    end.error = "timed out after " + durationText(run.timeout_s) + " and was stopped";
  } else if (load != nullptr && load->ended()) {
    end.error = "stress-ng ended before the run did (" + load->describeEnd() + ")";
  }
  return end;
}

// One run from an empty folder. An interrupted run writes no run.json: it is not done, and a
// resume runs it again.
RunEnd ExperimentRunner::execute(const RunPlan& run) const {
  fs::remove_all(run.folder);
  fs::create_directories(run.folder);
  std::unique_ptr<ChildProcess> load = startLoad(run);
  RunEnd end = runChild(run, load.get());
  load.reset();  // the load is part of this run only
  if (end.outcome == RunOutcome::kInterrupted) {
    return end;
  }
  writeRunJson(run, end);
  if (end.error.empty() && end.exit_code == 0 && fs::exists(run.folder + "/summary.json")) {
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
  const std::string why = !end.error.empty()   ? end.error
                          : end.exit_code == 0 ? "exit 0 but no summary.json"
                                               : "exit " + std::to_string(end.exit_code);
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

// A coop program another build made, with the programs its launches start beside it.
void checkBuild(const std::string& coop, const std::string& option) {
  if (access(coop.c_str(), X_OK) != 0) {
    throw ConfigError(option + ": no coop program at " + coop +
                      " (build it: scripts/build.sh in that checkout)");
  }
  const fs::path dir = fs::path(coop).parent_path();
  for (const char* sibling : kSiblings) {
    if (access((dir / sibling).c_str(), X_OK) != 0) {
      throw ConfigError(option + ": " + (dir / sibling).string() +
                        " is missing; coop launch starts it from beside " + coop);
    }
  }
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
  if (!options.baseline_binary.empty()) {
    options.baseline_binary = absolutePath(options.baseline_binary);
    checkBuild(options.baseline_binary, "--baseline");
  }
  const Plan plan = makePlan(experiment, options);
  if (options.dry_run) {
    printDryRun(experiment, plan, options);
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
