#pragma once
// Task-space (Cartesian) dynamics of Eq. (2) from the joint-space model by Property 1:
//   Mbar = J^-T M J^-1,  Cbar = J^-T (C - M J^-1 Jdot) J^-1,  Gbar = J^-T G.
// Written for square task Jacobians (TaskDim == Dof, as the 3-DOF translational case and a
// 6-DOF arm); a redundant arm would provide the dynamically consistent form instead.

#include <Eigen/LU>
#include <cmath>

#include "coop/core/model/arm_model.hpp"

namespace coop {

template <int Dim>
struct TaskSpaceDynamics {
  using Matrix = Eigen::Matrix<double, Dim, Dim>;
  using Vector = Eigen::Matrix<double, Dim, 1>;
  Matrix inertia = Matrix::Zero();           // Mbar(q)
  Matrix coriolis = Matrix::Zero();          // Cbar(q, qdot)
  Vector gravity = Vector::Zero();           // Gbar(q)
  Matrix jacobian = Matrix::Zero();          // J(q)
  Matrix jacobian_inverse = Matrix::Zero();  // J(q)^-1
  Vector task_velocity = Vector::Zero();     // xdot = J qdot
};

enum class TaskSpaceStatus { kOk, kSingular };

/// Fills `out` for the state (q, qdot). Returns kSingular (and leaves `out` partly written)
/// when |det J| is below the arm's threshold, so a controller can fall back to a safe action.
template <int Dof>
TaskSpaceStatus computeTaskSpaceDynamics(const ArmModel<Dof, Dof>& arm,
                                         const Eigen::Matrix<double, Dof, 1>& q,
                                         const Eigen::Matrix<double, Dof, 1>& qdot,
                                         TaskSpaceDynamics<Dof>& out) noexcept {
  typename ArmModel<Dof, Dof>::Dynamics joint;
  arm.dynamics(q, qdot, joint);
  out.jacobian = joint.jacobian;
  const double determinant = out.jacobian.determinant();
  if (!(std::abs(determinant) >= arm.minJacobianDeterminant())) {
    return TaskSpaceStatus::kSingular;
  }
  out.jacobian_inverse = out.jacobian.inverse();
  const auto& m = joint.inertia;
  const auto j_inv_t = out.jacobian_inverse.transpose();
  out.inertia = j_inv_t * m * out.jacobian_inverse;
  out.coriolis = j_inv_t * (joint.coriolis - m * out.jacobian_inverse * joint.jacobian_dot) *
                 out.jacobian_inverse;
  out.gravity = j_inv_t * joint.gravity;
  out.task_velocity = out.jacobian * qdot;
  return TaskSpaceStatus::kOk;
}

}  // namespace coop
