#pragma once
// The admittance controller of section III.A: the reference X_ri obeys the target dynamics
// M_d e''_a + D_d e'_a + K_d e_a = b_i h_ei (Eq. 5), solved for xddot_ri (Eq. 6) and integrated.
// It runs in the world frame, where the neighbours' references and the II.G estimates live;
// with diagonal isotropic gains (the paper's) the frame does not change the dynamics.

#include <cstddef>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/math/types.hpp"

namespace coop {

struct AdmittanceGains {
  Vec6 inertia = Vec6::Zero();    // diag M_d [kg, kg m^2]
  Vec6 damping = Vec6::Zero();    // diag D_d [N s/m, N m s/rad]
  Vec6 stiffness = Vec6::Zero();  // diag K_d [N/m, N m/rad]
};

/// Throws std::invalid_argument naming the entry unless every gain is finite and positive.
void validateAdmittanceGains(const AdmittanceGains& gains);

/// One neighbour's contribution: a_ij and the estimate of agent i's own reference from agent j's
/// (II.G), both in the world frame.
struct NeighbourReference {
  double weight = 0.0;
  CartesianState estimate;
};

struct AdmittanceInputs {
  /// b_i x_di: the leader's desired state for this agent's grasp point, or weight 0.
  double leader_weight = 0.0;
  CartesianState desired;
  const NeighbourReference* neighbours = nullptr;  // a_ij x~_ri^j for the neighbours heard
  std::size_t neighbour_count = 0;
  Wrench external_wrench = Wrench::Zero();  // h_ei, world frame
};

class AdmittanceController {
 public:
  explicit AdmittanceController(const AdmittanceGains& gains);

  void reset(const CartesianState& initial_reference) noexcept;

  /// Evaluates Eq. (6) at the present time t and returns the full reference X_r(t), its
  /// acceleration included; then integrates the internal state to t + dt for the next call.
  /// With no input at all (no leader, no neighbour heard yet) the reference holds still: there
  /// is nothing to be compliant about.
  const CartesianState& step(const AdmittanceInputs& inputs, double dt_s) noexcept;

  /// X_r(t) of the last step (before that, the initial reference).
  const CartesianState& reference() const noexcept { return output_; }
  /// e_a of Eq. (5) at the last step, for logging and the settling check.
  const Vec6& error() const noexcept { return error_; }

 private:
  AdmittanceGains gains_;
  Vec6 inverse_inertia_;
  CartesianState state_;   // pose and velocity at the time of the next step
  CartesianState output_;  // X_r at the last step
  Vec6 error_ = Vec6::Zero();
};

}  // namespace coop
