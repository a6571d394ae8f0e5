#pragma once
// The impedance baseline of section IV.B in its standard form (docs/model.md section 1), which
// gives M_d e'' + D_d e' + K_d e = h_e on the nominal model:
//   u = -h_e + Cbar xdot + Gbar + Mbar (xddot_d - M_d^-1 (D_d (xdot - xdot_d) + K_d (x - x_d)
//       - h_e)) + h_d

#include "coop/core/control/admittance.hpp"
#include "coop/core/control/task_error.hpp"
#include "coop/core/model/task_space.hpp"

namespace coop {

template <int TaskDim>
class ImpedanceController {
 public:
  using Vector = TaskVector<TaskDim>;

  /// The same M_d, D_d, K_d as the admittance controller (the paper's comparison).
  explicit ImpedanceController(const AdmittanceGains& gains) {
    validateAdmittanceGains(gains);
    inverse_inertia_ = gains.inertia.head<TaskDim>().cwiseInverse();
    damping_ = gains.damping.head<TaskDim>();
    stiffness_ = gains.stiffness.head<TaskDim>();
  }

  /// All arguments in the arm's base frame.
  Vector computeInput(const TaskSpaceTerms<TaskDim>& dynamics, const CartesianState& actual,
                      const CartesianState& desired, const Vector& external_wrench,
                      const Vector& feedforward) const noexcept {
    const Vector e = taskPoseError<TaskDim>(actual, desired);
    const Vector edot = dynamics.task_velocity - taskVelocity<TaskDim>(desired);
    const Vector acceleration =
        taskAcceleration<TaskDim>(desired) -
        inverse_inertia_.cwiseProduct(damping_.cwiseProduct(edot) + stiffness_.cwiseProduct(e) -
                                      external_wrench);
    return -external_wrench + dynamics.coriolis_force + dynamics.gravity +
           dynamics.inertia * acceleration + feedforward;
  }

 private:
  Vector inverse_inertia_;
  Vector damping_;
  Vector stiffness_;
};

}  // namespace coop
