#pragma once
// An agent lost mid-carry, as the in-process run injects it (docs/faults_model.md): at time_s
// the agent's controller stops, its arm gets the held command and then the drive's safe torque
// (CommandHold, as for any missing command), and it sends its neighbours nothing more. The
// survivors learn of it detection_delay_s later (over DDS: when the agent's liveliness lease
// runs out) and switch to the agent-loss rule. In the release variant the arm also lets go of
// the object at time_s.

#include <cstddef>
#include <string>
#include <vector>

#include "coop/core/control/agent_loss.hpp"
#include "coop/core/scenario/scenario.hpp"

namespace coop {

struct AgentFault {
  enum class Variant {
    kHold,     // the lost arm keeps its grasp
    kRelease,  // the lost arm lets go of the object
  };
  std::size_t agent = 0;  // agent index, 0-based (the agent number is agent + 1)
  double time_s = 0.0;    // lost from the first control step at or after this time
  Variant variant = Variant::kHold;
  double detection_delay_s = 0.0;  // the survivors apply the rule this long after time_s
};

struct RunFaults {
  std::vector<AgentFault> lost_agents;
  AgentLossRule rule;
};

/// "hold" or "release".
const char* variantName(AgentFault::Variant variant) noexcept;

/// Throws ConfigError "<scenario file>: faults.lost_agents[k].<field>: <problem>" unless every
/// agent exists and is lost once, every time lies in the run, delays are finite and
/// non-negative, and at least one agent survives.
void validateFaults(const RunFaults& faults, const Scenario& scenario);

/// The first control step at or after `time_s`.
std::size_t firstStepAtOrAfter(const Scenario& scenario, double time_s) noexcept;

}  // namespace coop
