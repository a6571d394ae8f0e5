#pragma once
// Task-space (Cartesian) dynamics of Eq. (2), Mbar xddot + Cbar xdot + Gbar = u, from the
// joint-space model. A square arm (TaskDim == Dof, the paper's 3-DOF arm) takes Property 1:
//   Mbar = J^-T M J^-1,  Cbar = J^-T (C - M J^-1 Jdot) J^-1,  Gbar = J^-T G.
// A redundant arm (Dof > TaskDim) takes the dynamically consistent form, with Jbar = M^-1 J^T Mbar
// in the place of J^-1:
//   Mbar = (J M^-1 J^T)^-1,  Cbar xdot = Jbar^T C qdot - Mbar Jdot qdot,  Gbar = Jbar^T G,
// and its self-motion, which u does not reach, is held up against gravity and damped in the null
// space of the task: J^T Gbar leaves N^T G of the gravity torque, which the null space takes.

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "coop/core/model/arm_model.hpp"

namespace coop {

/// What a task-space control law reads: the terms of Eq. (2) at one state, in the task's
/// coordinates only, whatever the arm's joint count.
template <int TaskDim>
struct TaskSpaceTerms {
  using Matrix = Eigen::Matrix<double, TaskDim, TaskDim>;
  using Vector = Eigen::Matrix<double, TaskDim, 1>;
  Matrix inertia = Matrix::Zero();         // Mbar(q)
  Matrix coriolis = Matrix::Zero();        // Cbar(q, qdot); a square arm's only (zero otherwise)
  Vector coriolis_force = Vector::Zero();  // Cbar xdot, the Coriolis and centripetal term of u
  Vector gravity = Vector::Zero();         // Gbar(q)
  Vector task_velocity = Vector::Zero();   // xdot = J qdot
};

/// The terms and the joint-space maps between the task and the arm's joints.
template <int TaskDim, int Dof = TaskDim>
struct TaskSpaceDynamics : TaskSpaceTerms<TaskDim> {
  using Jacobian = Eigen::Matrix<double, TaskDim, Dof>;
  using JacobianInverse = Eigen::Matrix<double, Dof, TaskDim>;
  using JointVector = Eigen::Matrix<double, Dof, 1>;
  Jacobian jacobian = Jacobian::Zero();                        // J(q)
  JacobianInverse jacobian_inverse = JacobianInverse::Zero();  // J^-1, or Jbar when redundant
  /// N^T (G - D qdot): the gravity J^T Gbar leaves out and the damping of the self-motion, in
  /// the task's null space (zero for a square arm). The joint torque is J^T u plus this.
  JointVector null_space_torque = JointVector::Zero();
};

enum class TaskSpaceStatus { kOk, kSingular };

/// The measure minJacobianDeterminant() bounds: |det J| for a square Jacobian, sqrt(det(J J^T))
/// (Yoshikawa's manipulability) for a wide one; both are the volume J maps a unit cube to.
template <int TaskDim, int Dof>
double jacobianMeasure(const Eigen::Matrix<double, TaskDim, Dof>& jacobian) noexcept {
  static_assert(Dof >= TaskDim, "an arm needs at least as many joints as its task has coordinates");
  if constexpr (Dof == TaskDim) {
    return std::abs(jacobian.determinant());
  } else {
    return std::sqrt(std::max(0.0, (jacobian * jacobian.transpose()).determinant()));
  }
}

/// True when the arm is regular enough at q for its task-space dynamics.
template <int Dof, int TaskDim>
bool isRegularAt(const ArmModel<Dof, TaskDim>& arm,
                 const Eigen::Matrix<double, Dof, 1>& q) noexcept {
  return jacobianMeasure<TaskDim, Dof>(arm.jacobian(q)) >= arm.minJacobianDeterminant();
}

/// Fills `out` for the state (q, qdot). Returns kSingular (and leaves `out` partly written)
/// when the Jacobian measure is below the arm's threshold, so a controller can fall back to a
/// safe action.
template <int Dof, int TaskDim>
TaskSpaceStatus computeTaskSpaceDynamics(const ArmModel<Dof, TaskDim>& arm,
                                         const Eigen::Matrix<double, Dof, 1>& q,
                                         const Eigen::Matrix<double, Dof, 1>& qdot,
                                         TaskSpaceDynamics<TaskDim, Dof>& out) noexcept {
  typename ArmModel<Dof, TaskDim>::Dynamics joint;
  arm.dynamics(q, qdot, joint);
  out.jacobian = joint.jacobian;
  // The negated comparison also refuses a NaN measure.
  if (!(jacobianMeasure<TaskDim, Dof>(out.jacobian) >= arm.minJacobianDeterminant())) {
    return TaskSpaceStatus::kSingular;
  }
  const auto& m = joint.inertia;
  out.task_velocity = out.jacobian * qdot;
  if constexpr (Dof == TaskDim) {
    out.jacobian_inverse = out.jacobian.inverse();
    const auto j_inv_t = out.jacobian_inverse.transpose();
    out.inertia = j_inv_t * m * out.jacobian_inverse;
    out.coriolis = j_inv_t * (joint.coriolis - m * out.jacobian_inverse * joint.jacobian_dot) *
                   out.jacobian_inverse;
    out.gravity = j_inv_t * joint.gravity;
    out.coriolis_force = out.coriolis * out.task_velocity;
  } else {
    const Eigen::LDLT<Eigen::Matrix<double, Dof, Dof>> m_factor(m);
    const Eigen::Matrix<double, Dof, TaskDim> m_inv_jt = m_factor.solve(out.jacobian.transpose());
    out.inertia = (out.jacobian * m_inv_jt).inverse();
    out.jacobian_inverse = m_inv_jt * out.inertia;
    const auto jbar_t = out.jacobian_inverse.transpose();
    out.coriolis.setZero();
    out.coriolis_force =
        jbar_t * (joint.coriolis * qdot) - out.inertia * (joint.jacobian_dot * qdot);
    out.gravity = jbar_t * joint.gravity;
    // N^T = I - J^T Jbar^T passes joint torques that change no task acceleration.
    const Eigen::Matrix<double, Dof, Dof> null_space_t =
        Eigen::Matrix<double, Dof, Dof>::Identity() - out.jacobian.transpose() * jbar_t;
    out.null_space_torque = null_space_t * (joint.gravity - arm.nullSpaceDamping() * qdot);
  }
  return TaskSpaceStatus::kOk;
}

}  // namespace coop
