#pragma once
// An agent lost mid-carry, as the in-process run injects it (docs/faults_model.md): at time_s
// the agent's controller stops, its arm gets the held command and then the drive's safe torque
// (CommandHold, as for any missing command), and it sends its neighbours nothing more. The
// survivors learn of it detection_delay_s later and switch to the agent-loss rule. In the
// release variant the arm also lets go of the object at time_s. (Over DDS the loss is a killed
// process, found by its silence: docs/faults_model.md.)

#include <cmath>
#include <cstddef>

#include "coop/core/scenario/faults.hpp"
#include "coop/core/scenario/scenario.hpp"

namespace coop {

/// The first control step at or after `time_s`.
inline std::size_t firstStepAtOrAfter(const Scenario& scenario, double time_s) noexcept {
  // The tolerance keeps a time that is a whole number of periods on its own step.
  return static_cast<std::size_t>(std::ceil(time_s * scenario.control_rate_hz - 1e-9));
}

}  // namespace coop
