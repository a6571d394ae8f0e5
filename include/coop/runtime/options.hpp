#pragma once
// What every node of the distributed runtime is told: the mode, the profile set, the domain
// and topic names, the timeouts; and the error a node reports to the user.

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/middleware/profiles.hpp"

namespace coop::runtime {

enum class Mode {
  kLockstep,  // the simulator waits for every command of a step: deterministic, fast
  kRealTime,  // every node on the wall clock at the control rate
};

/// "lockstep" or "realtime": the command line's and the experiment files' word for a mode.
const char* modeName(Mode mode) noexcept;
/// The mode of a word modeName gives; false for any other text.
bool modeFromName(const std::string& name, Mode& mode) noexcept;
const std::vector<std::string>& modeNames();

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
  bool rejoin = false;          // agent: join a running real-time run (it was lost, and restarted)
  /// Recorder: called with each recorded step's time [s], from the recorder's thread.
  std::function<void(double)> on_recorded;

  bool stopRequested() const noexcept { return stop != nullptr && stop->load(); }
};

/// A node failed in a way the user must see (peer missing, timeout, bad sample on the wire).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace coop::runtime
