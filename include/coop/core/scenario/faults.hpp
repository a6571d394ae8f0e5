#pragma once
// The faults a scenario declares (its optional `faults:` section, docs/faults_model.md): agents
// lost mid-carry. In process the run injects them (agent_fault.hpp); over DDS in real time the
// lost agent's process is killed at time_s and the others find the loss by its silence.

#include <cstddef>
#include <vector>

#include "coop/core/control/agent_loss.hpp"

namespace coop {

struct AgentFault {
  enum class Variant {
    kHold,     // the lost arm keeps its grasp
    kRelease,  // the lost arm lets go of the object
  };
  std::size_t agent = 0;  // agent index, 0-based (the agent number is agent + 1)
  double time_s = 0.0;    // lost from the first control step at or after this time
  Variant variant = Variant::kHold;
  /// In process: the survivors apply the rule this long after time_s. Over DDS the detection
  /// is what the middleware finds (realtime.agent_lost_after_s of silence), measured.
  double detection_delay_s = 0.0;
  /// Over DDS: the launcher starts the agent again this long after its kill, and it rejoins the
  /// running carry (`coop_agent --rejoin`); 0: it stays lost.
  double rejoin_after_s = 0.0;
  /// The rejoined agent's torque moves from the safe torque to its controller's over this long.
  double rejoin_ramp_s = 0.5;
};

struct RunFaults {
  std::vector<AgentFault> lost_agents;
  AgentLossRule rule;
};

/// "hold" or "release".
const char* variantName(AgentFault::Variant variant) noexcept;

struct Scenario;

/// Throws ConfigError "<scenario file>: faults.lost_agents[k].<field>: <problem>" unless every
/// agent exists and is lost once, every time lies in the run, delays are finite and
/// non-negative, and at least one agent survives.
void validateFaults(const RunFaults& faults, const Scenario& scenario);

/// The fault declared for agent `agent` (0-based), or nullptr.
inline const AgentFault* faultOf(const RunFaults& faults, std::size_t agent) noexcept {
  for (const AgentFault& f : faults.lost_agents) {
    if (f.agent == agent) {
      return &f;
    }
  }
  return nullptr;
}

}  // namespace coop
