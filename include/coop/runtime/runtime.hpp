#pragma once
// The distributed runtime's entry points: the simulator, one agent controller, the recorder.
// Each is one DDS participant that wires a side of the core loop (loop_sides.hpp) to topics; a
// program runs one node, the launcher's in-process mode runs them all as threads.

#include <nlohmann/json.hpp>
#include <string>

#include "coop/core/scenario/scenario.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {

/// Each sets up its node, connects, runs and returns its statistics as JSON (merged into
/// summary.json by the run).
nlohmann::json runSimulator(const Scenario& scenario, const Options& options);
nlohmann::json runAgent(const Scenario& scenario, const Options& options, std::size_t agent);
/// Writes the run folder; returns the summary.
nlohmann::json runRecorder(const Scenario& scenario, const Options& options);

/// Writes a node's statistics to options.stats_file, if set.
void writeStats(const Options& options, const nlohmann::json& stats);

/// Adds the nodes' statistics to out_dir/summary.json under "runtime"; returns the result.
nlohmann::json mergeRuntimeStats(const std::string& out_dir, const nlohmann::json& runtime_stats);

/// All nodes as threads of this process (intraprocess delivery); returns the summary.
/// Throws RuntimeError, naming the scenario, unless its faults can run with these options: an
/// agent killed mid-run needs real time (lockstep stops on a lost node) and a process per node
/// (the kill would end every node of one process).
void checkFaultsRunnable(const Scenario& scenario, const Options& options);

nlohmann::json runInOneProcess(const Scenario& scenario, const Options& options);

}  // namespace coop::runtime
