#pragma once
// The arm-model interface the controllers and the plant see. An arm provides kinematics and
// joint-space dynamics (Eq. 1) through fixed-size Eigen types; the task-space form (Eq. 2,
// Property 1) is derived from it in task_space.hpp. Another arm is a new subclass with its own
// Dof (up to kMaxJoints) and TaskDim: a square one (Dof == TaskDim) or a redundant one
// (Dof > TaskDim, whose self-motion the controller damps): no controller changes.

#include <Eigen/Core>

#include "coop/core/math/types.hpp"

namespace coop {

template <int Dof, int TaskDim>
class ArmModel {
 public:
  static constexpr int kDof = Dof;
  static constexpr int kTaskDim = TaskDim;
  using JointVector = Eigen::Matrix<double, Dof, 1>;
  using JointMatrix = Eigen::Matrix<double, Dof, Dof>;
  using TaskJacobian = Eigen::Matrix<double, TaskDim, Dof>;

  /// Everything the dynamics need at one state: J, Jdot, M, C and G, and the tip position the
  /// constraint needs at the same joint angles.
  struct Dynamics {
    Vec3 tip_position_m;
    TaskJacobian jacobian;
    TaskJacobian jacobian_dot;
    JointMatrix inertia;
    JointMatrix coriolis;
    JointVector gravity;
  };

  virtual ~ArmModel() = default;

  /// All of Dynamics in one call, so an arm can share the work between the terms (the Phantom
  /// Omni evaluates each sine and cosine once). Equal to the separate calls below.
  virtual void dynamics(const JointVector& q_rad, const JointVector& qdot_rad_s,
                        Dynamics& out) const noexcept {
    out.tip_position_m = tipPosition(q_rad);
    out.jacobian = jacobian(q_rad);
    out.jacobian_dot = jacobianDot(q_rad, qdot_rad_s);
    out.inertia = inertia(q_rad);
    out.coriolis = coriolis(q_rad, qdot_rad_s);
    out.gravity = gravity(q_rad);
  }

  /// Tip position in the arm's base frame [m].
  virtual Vec3 tipPosition(const JointVector& q_rad) const noexcept = 0;
  /// Task Jacobian: task velocity = J(q) qdot. For TaskDim = 3 this is the translational J_p.
  virtual TaskJacobian jacobian(const JointVector& q_rad) const noexcept = 0;
  /// Time derivative of the task Jacobian along qdot.
  virtual TaskJacobian jacobianDot(const JointVector& q_rad,
                                   const JointVector& qdot_rad_s) const noexcept = 0;
  /// Joint-space inertia M(q) [kg m^2].
  virtual JointMatrix inertia(const JointVector& q_rad) const noexcept = 0;
  /// Coriolis and centripetal matrix C(q, qdot), from M by Christoffel symbols, so that
  /// Mdot - 2C is skew-symmetric.
  virtual JointMatrix coriolis(const JointVector& q_rad,
                               const JointVector& qdot_rad_s) const noexcept = 0;
  /// Gravity torque G(q) = dV/dq [N m].
  virtual JointVector gravity(const JointVector& q_rad) const noexcept = 0;
  /// Gravitational potential energy V(q) [J].
  virtual double potentialEnergy(const JointVector& q_rad) const noexcept = 0;
  /// Joint angles that put the tip at position_m; false when it cannot be reached. q_rad is
  /// left untouched on failure.
  virtual bool inverseKinematics(const Vec3& position_m, JointVector& q_rad) const noexcept = 0;
  /// The Jacobian measure below which the task-space dynamics are refused as singular: |det J|
  /// for a square arm, sqrt(det(J J^T)) for a redundant one (task_space.hpp).
  virtual double minJacobianDeterminant() const noexcept = 0;
  /// A redundant arm's joint damping in the null space of its task [N m s/rad]: the torque
  /// -D qdot, projected so that it moves no task coordinate, keeps the self-motion the task does
  /// not fix from drifting on model error. Unused by a square arm, which has no such motion.
  virtual double nullSpaceDamping() const noexcept { return 0.0; }

 protected:
  ArmModel() = default;
  ArmModel(const ArmModel&) = default;
  ArmModel& operator=(const ArmModel&) = default;
};

}  // namespace coop
