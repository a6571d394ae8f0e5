#pragma once
// What acts at the joints besides the rigid-body dynamics: the friction of section IV.A and the
// actuators' torque limits.

#include <Eigen/Core>
#include <cmath>

namespace coop {

template <int Dof>
struct JointFriction {
  using Vector = Eigen::Matrix<double, Dof, 1>;
  Vector viscous_n_m_s_rad = Vector::Zero();  // tau_fv = viscous .* qdot
  Vector coulomb_n_m = Vector::Zero();        // tau_fc = coulomb .* sgn(qdot)
  /// 0 for the exact sign function; otherwise sgn(v) is replaced by tanh(v / smoothing) so a
  /// fixed-step integrator does not chatter around qdot = 0 [rad/s].
  double coulomb_smoothing_rad_s = 0.0;

  /// The friction torque on the joints (the tau_f of Eq. 1). The paper prints magnitudes; the
  /// sign here makes friction oppose motion, so it always dissipates energy.
  Vector torque(const Vector& qdot_rad_s) const noexcept {
    Vector tau;
    for (int k = 0; k < Dof; ++k) {
      const double v = qdot_rad_s(k);
      double sign;
      if (coulomb_smoothing_rad_s > 0.0) {
        sign = std::tanh(v / coulomb_smoothing_rad_s);
      } else {
        sign = (v > 0.0) - (v < 0.0);
      }
      tau(k) = -(viscous_n_m_s_rad(k) * v + coulomb_n_m(k) * sign);
    }
    return tau;
  }
};

template <int Dof>
struct TorqueLimits {
  using Vector = Eigen::Matrix<double, Dof, 1>;
  Vector max_abs_n_m = Vector::Zero();  // |tau|_max per joint

  /// Clamps a commanded torque to the actuator limits, which is what the hardware does. Returns
  /// the number of joints at their limit.
  int saturate(const Vector& commanded, Vector& applied) const noexcept {
    int saturated = 0;
    for (int k = 0; k < Dof; ++k) {
      const double limit = max_abs_n_m(k);
      if (commanded(k) > limit) {
        applied(k) = limit;
        ++saturated;
      } else if (commanded(k) < -limit) {
        applied(k) = -limit;
        ++saturated;
      } else {
        applied(k) = commanded(k);
      }
    }
    return saturated;
  }
};

}  // namespace coop
