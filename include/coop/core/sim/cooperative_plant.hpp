#pragma once
// The cooperative plant: N arms whose tips are rigidly attached to one rigid object by point
// contacts that pass force, not torque (Assumption 1 and section IV: the tips rotate freely about
// the grasp points), so three constraint equations per arm,
//   phi_i = p_tip,i(q_i) - (p_o + R_o r_i) = 0.
// Joint accelerations, object acceleration and the grasp forces are solved together (Lagrange
// multipliers, by the Schur complement of the KKT system, contact_mobility.hpp), integrated by RK4
// under a zero-order hold of the torques, and projected back onto the constraint manifold after
// every substep so that drift never accumulates. Written for arms of any joint count whose tip is
// the contact point (ArmModel<Dof, 3>); the library instantiates the paper's 3-DOF arm, and
// cooperative_plant.hxx instantiates another.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "coop/core/math/frames.hpp"
#include "coop/core/model/arm_model.hpp"
#include "coop/core/model/grasp.hpp"
#include "coop/core/model/joint_effects.hpp"
#include "coop/core/model/object.hpp"
#include "coop/core/sim/contact_mobility.hpp"

namespace coop {

struct PlantAgent {
  FrameTransform base_frame;  // world -> arm base (II.F)
  GraspGeometry grasp;        // r_i, delta_xi_i
};

template <int Dof>
struct CooperativePlantConfig {
  std::vector<PlantAgent> agents;
  ObjectParameters object;
  bool friction_enabled = true;
  JointFriction<Dof> friction;      // section IV.A, with the scenario's Coulomb smoothing
  TorqueLimits<Dof> torque_limits;  // applied to the commanded torques
  int substeps = 1;                 // physics steps per control period
};

/// What agent i's sensors report, world frame (the tip is the grasp point).
struct AgentMeasurement {
  JointValues q_rad;  // as many as the arm has joints
  JointValues qdot_rad_s;
  JointValues qddot_rad_s2;
  CartesianState tip;  // position, velocity, acceleration; orientation = grasp frame xi_o * delta_i
};

/// The external wrench agent i senses, h_ei: its block of G^+ h_e (docs/model.md section 4), as a
/// force sensor at the handle would split the wrench on the object among the grasps.
inline Wrench externalWrenchShare(const CartesianState& object,
                                  const std::vector<GraspGeometry>& grasps,
                                  const Wrench& external_wrench, std::size_t agent) noexcept {
  return distributeWrench(object.orientation, grasps, external_wrench, agent);
}

template <int Dof>
class CooperativePlant {
 public:
  using Arm = ArmModel<Dof, 3>;
  using JointVector = typename Arm::JointVector;
  using JointMatrix = typename Arm::JointMatrix;
  using Config = CooperativePlantConfig<Dof>;

  /// `arm` is the plant's own (model-error-scaled) arm model; it must outlive the plant.
  CooperativePlant(const Arm& arm, Config config);

  /// Places the object at `object` (at rest) and every arm at the joint angles that put its tip
  /// on its grasp point. Returns the index of an agent that cannot reach its grasp, or -1.
  int initialize(const CartesianState& object);

  /// Advances one control period dt with the commanded torques held (saturated to the limits)
  /// and the external wrench on the object's centre of mass (world frame).
  void step(const std::vector<JointValues>& commanded_torque_n_m, const Wrench& external_wrench,
            double dt_s) noexcept;

  std::size_t agentCount() const noexcept { return agents_.size(); }
  const AgentMeasurement& measurement(std::size_t i) const noexcept { return sensed_[i]; }
  const CartesianState& object() const noexcept { return object_; }
  /// Torque after saturation in the last step, and how many joints were at their limit.
  JointValues appliedTorque(std::size_t i) const noexcept { return agents_[i].applied_torque; }
  int saturatedJoints(std::size_t i) const noexcept { return agents_[i].saturated_joints; }
  /// The force arm i's tip applies to the object [N], world frame (zero once released).
  Vec3 graspForce(std::size_t i) const noexcept { return -agents_[i].lambda; }
  /// The part of the grasp forces that does not move the object: the null-space component of
  /// the point-contact grasp map G = [I ... I; S(R_o r_1) ... S(R_o r_N)] over the arms that hold
  /// the object [N], per agent (zero for a released arm).
  Vec3 internalForce(std::size_t i) const noexcept { return internal_force_[i]; }
  /// Largest |phi_i| [m] at the present state.
  double constraintViolation() const noexcept;
  /// Kinetic plus potential energy of arms and object [J].
  double totalEnergy() const noexcept;

  /// Arm i lets go of the object (docs/faults_model.md, the release variant): its constraint
  /// leaves the closed chain from the next step on, and the arm moves freely under its torque
  /// while the others keep the object. Allocates nothing.
  void releaseGrasp(std::size_t i) noexcept;
  /// False once arm i has released its grasp.
  bool holdsGrasp(std::size_t i) const noexcept { return attached_[i] != 0; }

  const Config& config() const noexcept { return config_; }

 private:
  struct ArmState {
    JointVector q = JointVector::Zero();
    JointVector qdot = JointVector::Zero();
  };
  struct State {
    std::vector<ArmState> arms;
    Vec3 object_position = Vec3::Zero();
    Quat object_orientation = Quat::Identity();
    Vec3 object_velocity = Vec3::Zero();
    Vec3 object_angular_velocity = Vec3::Zero();
  };
  struct Derivative {
    std::vector<ArmState> arms;  // (qdot, qddot)
    Vec3 object_velocity = Vec3::Zero();
    Eigen::Vector4d orientation_rate = Eigen::Vector4d::Zero();  // (w, x, y, z)
    Vec3 object_acceleration = Vec3::Zero();
    Vec3 object_angular_acceleration = Vec3::Zero();
  };
  struct AgentWork {
    typename Arm::Dynamics arm;                        // J, Jdot, M, C, G at the state evaluated
    JointVector evaluated_q = JointVector::Zero();     // the state `arm` was evaluated at
    JointVector evaluated_qdot = JointVector::Zero();  // (and the q-only terms below at q)
    bool evaluated = false;
    typename Arm::TaskJacobian world_jacobian;  // R_base^T J(q)
    JointMatrix inverse_inertia;                // M(q)^-1
    Mat3 mobility;                              // Jw M^-1 Jw^T
    JointVector free_acceleration;              // M^-1 (tau + tau_f - C qdot - G)
    Vec3 offset_world;                          // R_o r_i
    Vec3 constraint_bias;                       // gamma_i
    Vec3 lambda = Vec3::Zero();                 // constraint force on the tip [N], world
    JointVector applied_torque = JointVector::Zero();
    int saturated_joints = 0;
  };

  // Solves the constrained dynamics at `s`, writing accelerations into `d` and forces into work.
  void evaluate(const State& s, const Wrench& external_wrench, Derivative& d) noexcept;
  void buildMobility(const State& s) noexcept;              // world jacobians, M^-1, W
  void project(State& s) noexcept;                          // back onto phi = 0 and phidot = 0
  void applyCorrection(State& s, bool positions) noexcept;  // uses rhs_ / multipliers_
  void combine(const State& base, const Derivative& d, double h, State& out) const noexcept;
  void sense(const Wrench& external_wrench) noexcept;

  const Arm& arm_;
  Config config_;
  std::vector<AgentWork> agents_;
  std::vector<AgentMeasurement> sensed_;
  std::vector<Vec3> internal_force_;
  std::vector<std::uint8_t> attached_;  // arm i's tip is bound to the object
  State state_;
  CartesianState object_;
  // The constraint-space mobility W and its factors, sized once.
  ContactMobility contacts_;
  // W and its factorization depend on the joint angles, the object's orientation and the
  // grasps only: a state that moved only its velocities (a projection's last correction, then
  // the first RK4 stage) reuses them. The angles they were built at are each arm's
  // evaluated_q; the orientation is this.
  Quat mobility_orientation_ = Quat::Identity();
  bool mobility_current_ = false;
  Eigen::VectorXd rhs_;
  Eigen::VectorXd multipliers_;
  State stage_;
  Derivative k1_, k2_, k3_, k4_;
};

extern template class CooperativePlant<3>;

}  // namespace coop
