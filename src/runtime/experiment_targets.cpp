// The loads a cell runs beside and the targets the report judges it by: their tables, and the
// reading of an experiment file's `targets`.

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/runtime/experiment_file.hpp"
#include "coop/runtime/experiment_values.hpp"

namespace coop::runtime {
namespace {

using experiment_values::checkedBy;
using experiment_values::joined;
using experiment_values::reject;

// A target's limit: any finite number (a ratio, a share or a count).
const parameter::Rule kLimitRule{parameter::Kind::kNumber, "", {}, {}};

std::string targetMetricNames() {
  std::vector<std::string> names;
  for (const TargetMetricRow& row : targetMetricRows()) {
    names.emplace_back(row.name);
  }
  return joined(names);
}

// "safe_torque_percent_max" -> the metric and its direction; the key's node fails otherwise.
Target targetOf(const std::string& load, const std::string& key, const YamlNode& value) {
  Target t;
  t.load = load;
  for (const char* suffix : {"_max", "_min"}) {
    const std::string end(suffix);
    if (key.size() > end.size() && key.compare(key.size() - end.size(), end.size(), end) == 0) {
      t.metric = key.substr(0, key.size() - end.size());
      t.is_max = end == "_max";
    }
  }
  bool known = false;
  for (const TargetMetricRow& row : targetMetricRows()) {
    known = known || t.metric == row.name;
  }
  if (!known) {
    value.fail("", "a target is a metric with _max or _min (metrics: " + targetMetricNames() +
                       "), found " + parameter::quoted(key));
  }
  t.limit = checkedBy(value, kLimitRule).number;
  return t;
}

}  // namespace

const std::vector<ExperimentLoad>& experimentLoads() {
  static const std::vector<ExperimentLoad> loads = {
      {"idle", {}, "nothing is started beside the run"},
      // --cpu 0 is one worker per online CPU: every core busy at normal priority, so SCHED_FIFO
      // is what keeps the pace.
      {"cpu", {"--cpu", "0"}, "stress-ng --cpu 0, a busy worker on every CPU"},
      // The disk worker writes and reads in the results folder, on the recorder's file system.
      {"disk",
       {"--cpu", "0", "--hdd", "1"},
       "as cpu, and a stress-ng --hdd worker writing and reading files in the results folder"},
  };
  return loads;
}

const ExperimentLoad& experimentLoad(const std::string& name) {
  for (const ExperimentLoad& load : experimentLoads()) {
    if (name == load.name) {
      return load;
    }
  }
  throw std::invalid_argument("no load named " + name);
}

const std::vector<TargetMetricRow>& targetMetricRows() {
  static const std::vector<TargetMetricRow> rows = {
      {"safe_torque_percent", "%",
       "the worst agent's share of the steps on the simulator's safe torque"},
      {"commands_in_period_percent", "%",
       "the worst agent's share of the steps whose command arrived within its period"},
      {"object_rms_ratio", "",
       "the object's RMS error against its desired path over the lockstep reference's"},
      {"object_vs_lockstep_rms_mm", "mm", "the RMS distance of the object from the lockstep run"},
      {"rows_recorded_percent", "%", "the share of the steps the recorder wrote"},
      {"overruns_percent", "%", "the share of the simulator's steps that overran their period"},
      {"deadline_missed", "", "the DDS deadlines missed on every control topic"},
      {"sim_jitter_x_cyclictest", "",
       "the simulator's wake-up jitter p99 over cyclictest's p99 in the same run"},
      {"agent_jitter_vs_bound", "",
       "the worst agent's wake-up jitter p99 over cyclictest's p99 plus the simulator's step p99 "
       "(an agent below the simulator on shared cores may wait out one step of it)"},
      {"sim_cpu_us_per_period", "us", "the simulator's CPU time per control period"},
      {"agent_cpu_us_per_period", "us", "the busiest agent's CPU time per control period"},
      {"sim_wakeups_per_period", "", "the simulator's wake-ups per control period"},
      {"agent_wakeups_per_period", "", "the most-woken agent's wake-ups per control period"},
  };
  return rows;
}

std::vector<std::string> experimentLoadNames() {
  std::vector<std::string> names;
  for (const ExperimentLoad& load : experimentLoads()) {
    names.emplace_back(load.name);
  }
  return names;
}

// "idle (nothing), cpu (stress-ng --cpu 0: ...)": the table's words with their meaning.
std::string experimentLoadHelp() {
  std::string help;
  for (const ExperimentLoad& load : experimentLoads()) {
    help += (help.empty() ? "" : "; ") + std::string(load.name) + ", " + load.help;
  }
  return help;
}

// targets: {<load>: {<metric>_max: limit, <metric>_min: limit, ...}, ...}
void readExperimentTargets(const YamlNode& root, Experiment& e) {
  if (!root.has("targets")) {
    return;
  }
  const YamlNode targets = root.child("targets");
  if (!targets.raw().IsMap()) {
    reject(targets, "must be a mapping of load -> its limits");
  }
  const std::vector<std::string> loads = experimentLoadNames();
  for (const auto& entry : targets.raw()) {
    const std::string load = entry.first.Scalar();
    const YamlNode limits(entry.second, e.file, targets.path() + "." + load);
    if (std::find(loads.begin(), loads.end(), load) == loads.end()) {
      limits.fail("", "targets are given per load (" + joined(loads) + "), found " +
                          parameter::quoted(load));
    }
    if (!limits.raw().IsMap()) {
      reject(limits, "must be a mapping of <metric>_max or <metric>_min -> limit");
    }
    for (const auto& limit : limits.raw()) {
      const std::string key = limit.first.Scalar();
      e.targets.push_back(
          targetOf(load, key, YamlNode(limit.second, e.file, limits.path() + "." + key)));
    }
  }
}

}  // namespace coop::runtime
