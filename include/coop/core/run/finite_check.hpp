#pragma once
// A run stops the moment a number of its state or of its torques stops being finite: one NaN
// spreads through the coupled plant into every later row, so a run that goes on produces only
// garbage. The checks name the quantity; the caller adds the step and stops.

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "coop/core/run/loop_sides.hpp"

namespace coop {

/// The first quantity found not finite, or none.
struct NonFinite {
  const char* quantity = nullptr;  // "commanded joint torque", "object pose", ...
  int agent = -1;                  // 0-based; -1 for the object
  double value = 0.0;              // the offending number (nan, inf or -inf)
  explicit operator bool() const noexcept { return quantity != nullptr; }
};

// firstNonFinite(step): the first non-finite number of a step's record: the object's desired
// and actual state, then each agent's tip, commanded and applied joint torque, reference and
// desired state and grasp forces. nonFiniteTorque, nonFiniteReference: an agent's own checks of
// the torque and the reference it computed, before it sends them. Both allocation-free, for the
// real-time loops. describeNonFinite: "step 12 (t = 0.012 s): agent 2 commanded joint torque is not
// finite (nan)".
namespace finite_detail {

// Records the first non-finite entry of `values` as `quantity`; false when one is found.
template <class Vector>
inline bool finite(const Vector& values, const char* quantity, int agent, NonFinite& bad) noexcept {
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values(k))) {
      bad = {quantity, agent, values(k)};
      return false;
    }
  }
  return true;
}

inline bool finiteState(const CartesianState& s, const char* pose, const char* twist, int agent,
                        NonFinite& bad) noexcept {
  return finite(s.position, pose, agent, bad) && finite(s.orientation.coeffs(), pose, agent, bad) &&
         finite(s.linear_velocity, twist, agent, bad) &&
         finite(s.angular_velocity, twist, agent, bad);
}

inline bool finiteAgent(const AgentRecord& r, int i, NonFinite& bad) noexcept {
  return finite(r.actual, "tip position", i, bad) &&
         finite(r.torque_commanded, "commanded joint torque", i, bad) &&
         finite(r.torque_applied, "applied joint torque", i, bad) &&
         finiteState(r.reference, "reference pose", "reference velocity", i, bad) &&
         finiteState(r.desired, "desired pose", "desired velocity", i, bad) &&
         finite(r.grasp_force, "grasp force", i, bad) &&
         finite(r.internal_force, "internal force", i, bad);
}

}  // namespace finite_detail

inline NonFinite firstNonFinite(const StepRecord& step) noexcept {
  using namespace finite_detail;
  NonFinite bad;
  if (!finiteState(step.object_actual, "object pose", "object velocity", -1, bad) ||
      !finiteState(step.object_desired, "desired object pose", "desired object velocity", -1,
                   bad) ||
      !finite(step.external_force, "external force", -1, bad) ||
      !std::isfinite(step.constraint_violation_m)) {
    return bad.quantity != nullptr
               ? bad
               : NonFinite{"grasp constraint residual", -1, step.constraint_violation_m};
  }
  for (std::size_t i = 0; i < step.agents.size(); ++i) {
    if (!finiteAgent(step.agents[i], static_cast<int>(i), bad)) {
      return bad;
    }
  }
  return bad;
}

inline NonFinite nonFiniteTorque(const JointValues& torque_n_m, std::size_t agent) noexcept {
  using namespace finite_detail;
  NonFinite bad;
  finite(torque_n_m, "commanded joint torque", static_cast<int>(agent), bad);
  return bad;
}

/// An agent's check of its reference before it sends it: in lockstep a neighbour or the
/// recorder would refuse it, but the recorder may lag a few steps behind the others, and the
/// run must stop at this step, as the in-process run does.
inline NonFinite nonFiniteReference(const CartesianState& reference, std::size_t agent) noexcept {
  using namespace finite_detail;
  NonFinite bad;
  finiteState(reference, "reference pose", "reference velocity", static_cast<int>(agent), bad);
  return bad;
}

inline std::string describeNonFinite(const NonFinite& bad, std::size_t step, double time_s) {
  char text[200];
  const std::string who = bad.agent < 0 ? "" : "agent " + std::to_string(bad.agent + 1) + " ";
  std::snprintf(text, sizeof(text), "step %zu (t = %.6g s): %s%s is not finite (%g)", step, time_s,
                who.c_str(), bad.quantity, bad.value);
  return text;
}

/// A run stopped on a non-finite number; what() names the step and the quantity.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace coop
