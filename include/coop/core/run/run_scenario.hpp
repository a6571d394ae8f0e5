#pragma once
// One in-process run of a scenario into a run folder: the loop every caller (the coop CLI, the
// paper-case tests) shares.

#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "coop/core/run/agent_fault.hpp"
#include "coop/core/scenario/scenario.hpp"

namespace coop {

/// Runs the scenario to its end, writing timeseries.csv, scenario.yaml and summary.json into
/// `folder`; returns the summary. `progress`, if set, is called after every step with the
/// simulation time [s]. The scenario's faults, if any, are injected as the run goes
/// (agent_fault.hpp) and listed in the summary.
nlohmann::json runScenario(const Scenario& scenario, const std::string& folder,
                           const std::function<void(double)>& progress = {});

}  // namespace coop
