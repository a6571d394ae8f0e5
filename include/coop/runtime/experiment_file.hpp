#pragma once
// An experiment file (experiments/*.yaml): base scenarios, profile sets, a matrix of conditions,
// repeats, a run length, and the targets the report judges each cell by. Loading validates every
// key and expands the matrix into cells, so a bad file fails before the first run. The runner
// (experiment.hpp) turns each cell into a `coop launch`.

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace coop::runtime {

/// What one cell changes; a value left at its default means "as the scenario and the profile
/// set say".
struct ExperimentConditions {
  std::string mode = "realtime";  // realtime | lockstep
  std::string transport;          // "" | intraprocess | shared_memory | data_sharing | udp_loopback
  std::string reliability;        // "" | best_effort | reliable
  int history_depth = 0;          // 0: the set's; else KEEP_LAST depth, 1 .. 10000
  double deadline_ms = 0.0;       // 0: the set's; else > 0, on the topics that declare one
  double sensor_rate_hz = 0.0;    // 0: the control rate; else divides the control rate
  int loss_percent = 0;           // 0 .. 100, data messages the test UDP transport drops
  double delay_mean_s = 0.0;      // >= 0, extra delay on the inter-agent channels (wall time)
  double delay_amplitude_s = 0.0;  // 0 .. delay_mean_s
  double control_rate_hz = 0.0;    // 0: the scenario's; else timing.control_rate_hz
  std::string load = "idle";       // a row of experimentLoads(): what runs beside the cell
  std::string variant;             // "" or a key of Experiment::variants
};

/// What a cell's `load` starts beside its run: a machine load as a user meets one.
struct ExperimentLoad {
  const char* name;                    // "idle", "cpu", "disk"
  std::vector<std::string> stress_ng;  // stress-ng's workers; empty: nothing is started
  const char* help;
};
/// The one table of loads, in the order --help and the docs give them.
const std::vector<ExperimentLoad>& experimentLoads();
const ExperimentLoad& experimentLoad(const std::string& name);  // a name of the table

/// A figure the report can judge a cell by. A target names it with a _max or _min suffix.
struct TargetMetricRow {
  const char* name;  // as the report computes it: "safe_torque_percent"
  const char* unit;
  const char* help;
};
const std::vector<TargetMetricRow>& targetMetricRows();

/// One limit of `targets`: the cells of `load` pass when the median of `metric` is at most
/// (`is_max`) or at least the limit.
struct Target {
  std::string load;
  std::string metric;
  bool is_max = true;
  double limit = 0.0;
};

struct ExperimentCell {
  std::string id;             // "c003-loss_percent=10", unique, usable as a folder name
  std::string scenario_file;  // as resolved from the experiment file's folder
  std::string profile;        // profile set
  ExperimentConditions conditions;
  /// The matrix keys and values of this cell as written in the file, in the file's order,
  /// plus "scenario" and "profile" when more than one was given (for report columns).
  std::vector<std::pair<std::string, std::string>> varied;
  std::vector<std::string> overrides;  // scenario --set edits of the cell's variant
};

struct Experiment {
  std::string file;
  std::string name;  // [a-z0-9_-]+
  std::string description;
  double duration_s = 0.0;             // of each run, > 0
  int repeats = 1;                     // 1 .. 100
  std::vector<std::string> scenarios;  // resolved paths, existing files
  std::vector<std::string> profiles;   // profile set names, at least one
  std::string profiles_file;           // resolved path, or "" for the default file
  std::map<std::string, std::vector<std::string>> variants;  // name -> scenario overrides
  bool cyclictest = false;      // measure the machine's timer floor beside every real-time run
  std::vector<Target> targets;  // by load, in the file's order
  std::vector<std::string> overrides;  // command-line edits applied to the file
  std::vector<ExperimentCell> cells;   // scenarios x profiles x matrix, in that nesting order
};

/// Loads and validates an experiment file, after the "dotted.key=value" `overrides` (the same
/// edits a scenario takes: the key must exist in the file). Throws ConfigError reading
/// "<file>: <key.path>: <problem>, found <value>".
Experiment loadExperiment(const std::string& path, const std::vector<std::string>& overrides = {});

/// The condition keys `fixed` and `matrix` accept, in their table's order.
std::vector<std::string> experimentConditionKeys();

/// Each condition key for a reader: its name, the values it takes ("(0, 3.6e+06] ms",
/// "best_effort, reliable") and what it changes.
struct ExperimentConditionRow {
  std::string key;
  std::string allowed;
  std::string help;
};
std::vector<ExperimentConditionRow> experimentConditionRows();

}  // namespace coop::runtime
