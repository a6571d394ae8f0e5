#pragma once
// The distributed runtime's nodes: the simulator, one agent controller, the recorder. Each is
// one DDS participant that wires a side of the core loop (loop_sides.hpp) to topics; a program
// runs one node, the launcher's in-process mode runs them all as threads.

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/profiles.hpp"

namespace coop::runtime {

enum class Mode {
  kLockstep,  // the simulator waits for every command of a step: deterministic, fast
  kRealTime,  // every node on the wall clock at the control rate
};

struct Options {
  std::string scenario_path;
  std::vector<std::string> overrides;  // scenario --set edits, the same for every node
  dds::ProfileSelection profiles;
  int domain = 0;
  std::string topic_prefix = "coop";  // distinct prefixes keep runs on one domain apart
  Mode mode = Mode::kLockstep;
  double discovery_timeout_s = 20.0;
  double step_timeout_s = 5.0;  // lockstep: longest wait for one step's inputs
  std::string out_dir;          // recorder: the run folder
  std::string stats_file;       // if set, the node writes its timing statistics there (JSON)
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler: end cleanly
  bool in_one_process = false;  // set by runInOneProcess: every node a thread of one process
  /// Recorder: called with each recorded step's time [s], from the recorder's thread.
  std::function<void(double)> on_recorded;
};

/// A node failed in a way the user must see (peer missing, timeout, bad sample on the wire).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Topic names: one topic per agent and kind (see README: keyed topics rule out data sharing).
struct Topics {
  std::string prefix;
  std::string agentState(std::size_t i) const {
    return prefix + "/agent_" + std::to_string(i + 1) + "/state";
  }
  std::string externalWrench(std::size_t i) const {
    return prefix + "/agent_" + std::to_string(i + 1) + "/external_wrench";
  }
  std::string reference(std::size_t i) const {
    return prefix + "/agent_" + std::to_string(i + 1) + "/reference";
  }
  std::string command(std::size_t i) const {
    return prefix + "/agent_" + std::to_string(i + 1) + "/command";
  }
  std::string objectDesired() const { return prefix + "/object/desired"; }
  std::string objectState() const { return prefix + "/object/state"; }
  std::string plantStatus() const { return prefix + "/plant/status"; }
  std::string recorderProgress() const { return prefix + "/recorder/progress"; }
  std::string ready() const { return prefix + "/ready"; }
};

/// Each returns its statistics as JSON (merged into summary.json by the recorder's run).
nlohmann::json runSimulator(const Scenario& scenario, const Options& options);
nlohmann::json runAgent(const Scenario& scenario, const Options& options, std::size_t agent);
/// Writes the run folder; returns the summary.
nlohmann::json runRecorder(const Scenario& scenario, const Options& options);

/// Writes a node's statistics to options.stats_file, if set.
void writeStats(const Options& options, const nlohmann::json& stats);

/// Adds the nodes' statistics to out_dir/summary.json under "runtime"; returns the result.
nlohmann::json mergeRuntimeStats(const std::string& out_dir, const nlohmann::json& runtime_stats);

/// All nodes as threads of this process (intraprocess delivery); returns the summary.
nlohmann::json runInOneProcess(const Scenario& scenario, const Options& options);

}  // namespace coop::runtime
