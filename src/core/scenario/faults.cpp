#include "coop/core/scenario/faults.hpp"

#include <cmath>
#include <sstream>

#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {
namespace {

[[noreturn]] void fail(const Scenario& scenario, std::size_t k, const char* field,
                       const std::string& problem) {
  std::ostringstream m;
  m << scenario.path << ": faults.lost_agents[" << k << "]." << field << ": " << problem;
  throw ConfigError(m.str());
}

}  // namespace

const char* variantName(AgentFault::Variant variant) noexcept {
  return variant == AgentFault::Variant::kRelease ? "release" : "hold";
}

void validateFaults(const RunFaults& faults, const Scenario& scenario) {
  const std::size_t n = scenario.agentCount();
  std::vector<bool> lost(n, false);
  for (std::size_t k = 0; k < faults.lost_agents.size(); ++k) {
    const AgentFault& f = faults.lost_agents[k];
    if (f.agent >= n) {
      fail(scenario, k, "agent",
           std::to_string(f.agent + 1) + " is not an agent of the scenario (1 .. " +
               std::to_string(n) + ")");
    }
    if (lost[f.agent]) {
      fail(scenario, k, "agent", std::to_string(f.agent + 1) + " is already lost");
    }
    lost[f.agent] = true;
    if (!std::isfinite(f.time_s) || f.time_s < 0.0 || f.time_s >= scenario.duration_s) {
      std::ostringstream m;
      m << f.time_s << " must lie in [0, " << scenario.duration_s << ") s, the run";
      fail(scenario, k, "time_s", m.str());
    }
    if (f.rejoin_after_s > 0.0 && f.variant == AgentFault::Variant::kRelease) {
      fail(scenario, k, "rejoin_after_s",
           "a released arm cannot grasp again: rejoining needs the hold variant");
    }
    if (!std::isfinite(f.detection_delay_s) || f.detection_delay_s < 0.0) {
      std::ostringstream m;
      m << f.detection_delay_s << " must be finite and non-negative [s]";
      fail(scenario, k, "detection_delay_s", m.str());
    }
  }
  if (!faults.lost_agents.empty() && faults.lost_agents.size() >= n) {
    fail(scenario, faults.lost_agents.size() - 1, "agent",
         "every agent would be lost; at least one must carry the object");
  }
}

}  // namespace coop
