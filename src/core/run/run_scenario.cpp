#include "coop/core/run/run_scenario.hpp"

#include <chrono>

#include "coop/core/run/closed_loop.hpp"
#include "coop/core/run/finite_check.hpp"
#include "coop/core/run/run_recorder.hpp"

namespace coop {

namespace {

nlohmann::json faultsSummary(const RunFaults& faults) {
  nlohmann::json list = nlohmann::json::array();
  for (const AgentFault& f : faults.lost_agents) {
    list.push_back({{"agent", f.agent + 1},
                    {"time_s", f.time_s},
                    {"variant", variantName(f.variant)},
                    {"detection_delay_s", f.detection_delay_s}});
  }
  return list;
}

}  // namespace

nlohmann::json runScenario(const Scenario& scenario, const std::string& folder,
                           const std::function<void(double)>& progress) {
  const RunFaults& faults = scenario.faults;
  for (const AgentFault& f : faults.lost_agents) {
    if (f.rejoin_after_s > 0.0) {
      throw ConfigError(scenario.path + ": faults.lost_agents: agent " +
                        std::to_string(f.agent + 1) +
                        " rejoins (rejoin_after_s), which only a distributed run does: `coop "
                        "launch --mode realtime`");
    }
  }
  ClosedLoop loop(scenario);
  RunRecorder recorder(scenario, folder);
  const auto start = std::chrono::steady_clock::now();
  while (!loop.done()) {
    loop.step();
    recorder.record(loop.record());
    // A NaN spreads to every later number: stop on the first, its row written, no summary.
    if (const NonFinite bad = firstNonFinite(loop.record())) {
      throw NonFiniteError(scenario.path + ": the run stopped at " +
                           describeNonFinite(bad, loop.record().step, loop.record().time_s) + " (" +
                           folder + "/timeseries.csv ends with that step)");
    }
    if (progress) {
      progress(loop.time());
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json extra = {{"dropped_delay_samples", loop.droppedSamples()}, {"mode", "in_process"}};
  if (!faults.lost_agents.empty()) {
    extra["lost_agents"] = faultsSummary(faults);
    extra["orphan_hears_leader"] = faults.rule.orphan_hears_leader;
  }
  return recorder.finish(wall, extra);
}

}  // namespace coop
