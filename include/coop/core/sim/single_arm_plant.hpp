#pragma once
// One free arm (no object) integrated with classical RK4 under a zero-order-hold torque:
// M qddot + C qdot + G = tau + tau_ext + tau_f (Eq. 1). The plant for single-agent demos and
// controller tests; the cooperative closed chain is a separate plant.

#include <Eigen/Cholesky>

#include "coop/core/model/arm_model.hpp"
#include "coop/core/model/joint_effects.hpp"

namespace coop {

template <int Dof>
class SingleArmPlant {
 public:
  using Arm = ArmModel<Dof, Dof>;
  using JointVector = typename Arm::JointVector;

  /// friction may be null for a frictionless plant. The arm (often a model-error-scaled copy)
  /// and the friction must outlive the plant.
  SingleArmPlant(const Arm& arm, const JointFriction<Dof>* friction) noexcept
      : arm_(arm), friction_(friction) {}

  void reset(const JointVector& q_rad, const JointVector& qdot_rad_s) noexcept {
    q_ = q_rad;
    qdot_ = qdot_rad_s;
  }

  /// Advances by dt with constant applied torque (already saturated) and external joint torque.
  void step(const JointVector& tau, const JointVector& tau_external, double dt_s) noexcept {
    const JointVector q0 = q_, v0 = qdot_;
    const JointVector a1 = acceleration(q0, v0, tau, tau_external);
    const JointVector q1 = q0 + 0.5 * dt_s * v0, v1 = v0 + 0.5 * dt_s * a1;
    const JointVector a2 = acceleration(q1, v1, tau, tau_external);
    const JointVector q2 = q0 + 0.5 * dt_s * v1, v2 = v0 + 0.5 * dt_s * a2;
    const JointVector a3 = acceleration(q2, v2, tau, tau_external);
    const JointVector q3 = q0 + dt_s * v2, v3 = v0 + dt_s * a3;
    const JointVector a4 = acceleration(q3, v3, tau, tau_external);
    q_ = q0 + dt_s / 6.0 * (v0 + 2.0 * v1 + 2.0 * v2 + v3);
    qdot_ = v0 + dt_s / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }

  JointVector acceleration(const JointVector& q, const JointVector& qdot, const JointVector& tau,
                           const JointVector& tau_external) const noexcept {
    JointVector rhs = tau + tau_external - arm_.coriolis(q, qdot) * qdot - arm_.gravity(q);
    if (friction_ != nullptr) {
      rhs += friction_->torque(qdot);
    }
    return arm_.inertia(q).ldlt().solve(rhs);
  }

  const JointVector& q() const noexcept { return q_; }
  const JointVector& qdot() const noexcept { return qdot_; }

 private:
  const Arm& arm_;
  const JointFriction<Dof>* friction_;
  JointVector q_ = JointVector::Zero();
  JointVector qdot_ = JointVector::Zero();
};

}  // namespace coop
