#pragma once
// The definitions of CooperativePlant, for the library's instantiation (cooperative_plant.cpp)
// and for an arm kind that instantiates its own: include this, then
//   template class coop::CooperativePlant<Dof>;

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/model/task_space.hpp"
#include "coop/core/sim/cooperative_plant.hpp"

namespace coop {
namespace detail {

inline Eigen::Vector4d quaternionRate(const Quat& xi, const Vec3& omega) noexcept {
  // xidot = 1/2 [0, omega] * xi for a world-frame angular velocity.
  const Quat rate = Quat(0.0, omega.x(), omega.y(), omega.z()) * xi;
  return 0.5 * Eigen::Vector4d(rate.w(), rate.x(), rate.y(), rate.z());
}

inline Quat addRate(const Quat& xi, const Eigen::Vector4d& rate, double h) noexcept {
  return Quat(xi.w() + h * rate(0), xi.x() + h * rate(1), xi.y() + h * rate(2),
              xi.z() + h * rate(3));
}

}  // namespace detail

template <int Dof>
CooperativePlant<Dof>::CooperativePlant(const Arm& arm, Config config)
    : arm_(arm), config_(std::move(config)), contacts_(config_.agents.size()) {
  const std::size_t n = config_.agents.size();
  if (n == 0) {
    throw std::invalid_argument("agents: the plant needs at least one arm");
  }
  if (config_.substeps < 1) {
    throw std::invalid_argument("physics_substeps: must be at least 1");
  }
  if (!(config_.object.mass_kg > 0.0)) {
    throw std::invalid_argument("object.mass_kg: must be positive");
  }
  agents_.resize(n);
  sensed_.resize(n);
  internal_force_.assign(n, Vec3::Zero());
  attached_.assign(n, 1);
  const auto rows = static_cast<Eigen::Index>(3 * n);
  rhs_.setZero(rows);
  multipliers_.setZero(rows);
  for (State* s : {&state_, &stage_}) {
    s->arms.resize(n);
  }
  for (Derivative* d : {&k1_, &k2_, &k3_, &k4_}) {
    d->arms.resize(n);
  }
}

template <int Dof>
int CooperativePlant<Dof>::initialize(const CartesianState& object) {
  state_.object_position = object.position;
  state_.object_orientation = object.orientation.normalized();
  state_.object_velocity.setZero();
  state_.object_angular_velocity.setZero();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const PlantAgent& a = config_.agents[i];
    const Vec3 grasp_world = object.position + state_.object_orientation * a.grasp.offset_object_m;
    JointVector q = JointVector::Zero();
    if (!arm_.inverseKinematics(a.base_frame.pointToFrame(grasp_world), q) ||
        !isRegularAt(arm_, q)) {
      return static_cast<int>(i);
    }
    state_.arms[i].q = q;
    state_.arms[i].qdot.setZero();
    agents_[i].applied_torque.setZero();
    agents_[i].saturated_joints = 0;
  }
  project(state_);
  sense(Wrench::Zero());
  // The arms start at rest, holding: report no acceleration rather than that of a free fall
  // under zero torque, which no controller has commanded.
  for (AgentMeasurement& m : sensed_) {
    m.qddot_rad_s2.setZero();
    m.tip.linear_acceleration.setZero();
    m.tip.angular_acceleration.setZero();
  }
  object_.linear_acceleration.setZero();
  object_.angular_acceleration.setZero();
  return -1;
}

template <int Dof>
void CooperativePlant<Dof>::buildMobility(const State& s) noexcept {
  const std::size_t n = agents_.size();
  const Mat3 rotation = s.object_orientation.toRotationMatrix();
  bool every_arm_at_its_angles = true;  // W depends on the angles, not on the velocities
  for (std::size_t i = 0; i < n; ++i) {
    AgentWork& w = agents_[i];
    const ArmState& a = s.arms[i];
    // A step starts where the last one sensed, and a projection's velocity correction keeps the
    // joint angles: the terms already evaluated there are the same, bit for bit.
    const bool same_angles = w.evaluated && a.q == w.evaluated_q;
    every_arm_at_its_angles = every_arm_at_its_angles && same_angles;
    if (!same_angles || a.qdot != w.evaluated_qdot) {
      arm_.dynamics(a.q, a.qdot, w.arm);
      w.evaluated_qdot = a.qdot;
    }
    if (!same_angles) {
      const Mat3& base = config_.agents[i].base_frame.rotation();
      w.world_jacobian = base.transpose() * w.arm.jacobian;
      w.inverse_inertia = w.arm.inertia.inverse();
      w.mobility = w.world_jacobian * w.inverse_inertia * w.world_jacobian.transpose();
      w.evaluated_q = a.q;
      w.evaluated = true;
    }
    w.offset_world = rotation * config_.agents[i].grasp.offset_object_m;
  }
  if (mobility_current_ && every_arm_at_its_angles &&
      s.object_orientation.coeffs() == mobility_orientation_.coeffs()) {
    return;  // the same configuration: the same W, bit for bit
  }
  // W_ik = delta_ik Jw_i M_i^-1 Jw_i^T + B_i M_o^-1 B_k^T with B_i = [I, S(d_i)].
  const Mat3 inertia_world = rotation * config_.object.inertia_body_kg_m2 * rotation.transpose();
  for (std::size_t i = 0; i < n; ++i) {
    contacts_.setArm(i, agents_[i].mobility, agents_[i].offset_world, attached_[i] != 0);
  }
  contacts_.factor(config_.object.mass_kg, inertia_world);
  mobility_orientation_ = s.object_orientation;
  mobility_current_ = true;
}

template <int Dof>
void CooperativePlant<Dof>::evaluate(const State& s, const Wrench& external_wrench,
                                     Derivative& d) noexcept {
  buildMobility(s);
  const std::size_t n = agents_.size();
  const ObjectParameters& obj = config_.object;
  const Mat3 rotation = s.object_orientation.toRotationMatrix();
  const Mat3 inertia_world = rotation * obj.inertia_body_kg_m2 * rotation.transpose();
  const Mat3 inverse_inertia_world = inertia_world.inverse();
  const Vec3& omega = s.object_angular_velocity;

  // Unconstrained accelerations of the object (Eq. 3 with h_o = 0).
  const Vec3 object_free = obj.gravity_m_s2 + external_wrench.head<3>() / obj.mass_kg;
  const Vec3 object_free_angular =
      inverse_inertia_world * (external_wrench.tail<3>() - omega.cross(inertia_world * omega));

  for (std::size_t i = 0; i < n; ++i) {
    AgentWork& w = agents_[i];
    const ArmState& a = s.arms[i];
    JointVector generalized = w.applied_torque - w.arm.coriolis * a.qdot - w.arm.gravity;
    if (config_.friction_enabled) {
      generalized += config_.friction.torque(a.qdot);
    }
    w.free_acceleration = w.inverse_inertia * generalized;
    const Mat3& base = config_.agents[i].base_frame.rotation();
    // gamma_i = -Jwdot qdot + omega x (omega x d_i): what phiddot = 0 leaves after the
    // acceleration terms.
    w.constraint_bias = -base.transpose() * (w.arm.jacobian_dot * a.qdot) +
                        omega.cross(omega.cross(w.offset_world));
    const Vec3 free_phiddot = w.world_jacobian * w.free_acceleration - object_free +
                              skew(w.offset_world) * object_free_angular;
    rhs_.segment<3>(static_cast<Eigen::Index>(3 * i)) =
        attached_[i] != 0 ? Vec3(w.constraint_bias - free_phiddot) : Vec3::Zero();
  }
  contacts_.solve(rhs_, multipliers_);

  Vec3 force_on_object = Vec3::Zero();
  Vec3 torque_on_object = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    AgentWork& w = agents_[i];
    w.lambda = multipliers_.segment<3>(static_cast<Eigen::Index>(3 * i));
    d.arms[i].q = s.arms[i].qdot;
    d.arms[i].qdot =
        w.free_acceleration + w.inverse_inertia * (w.world_jacobian.transpose() * w.lambda);
    force_on_object -= w.lambda;
    torque_on_object -= w.offset_world.cross(w.lambda);
  }
  d.object_velocity = s.object_velocity;
  d.orientation_rate = detail::quaternionRate(s.object_orientation, omega);
  d.object_acceleration = object_free + force_on_object / obj.mass_kg;
  d.object_angular_acceleration = object_free_angular + inverse_inertia_world * torque_on_object;
}

template <int Dof>
void CooperativePlant<Dof>::applyCorrection(State& s, bool positions) noexcept {
  // Delta nu = -M^-1 A^T y with W y = residual: the mass-weighted least change that cancels the
  // residual to first order.
  contacts_.solve(rhs_, multipliers_);
  const Mat3 rotation = s.object_orientation.toRotationMatrix();
  const Mat3 inertia_world = rotation * config_.object.inertia_body_kg_m2 * rotation.transpose();
  Vec3 object_linear = Vec3::Zero();
  Vec3 object_angular_impulse = Vec3::Zero();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentWork& w = agents_[i];
    const Vec3 y = multipliers_.segment<3>(static_cast<Eigen::Index>(3 * i));
    const JointVector joint = -w.inverse_inertia * (w.world_jacobian.transpose() * y);
    if (positions) {
      s.arms[i].q += joint;
    } else {
      s.arms[i].qdot += joint;
    }
    object_linear += y;
    object_angular_impulse += w.offset_world.cross(y);
  }
  const Vec3 linear = object_linear / config_.object.mass_kg;
  const Vec3 angular = inertia_world.inverse() * object_angular_impulse;
  if (positions) {
    s.object_position += linear;
    s.object_orientation = integrateOrientation(s.object_orientation, angular, 1.0);
  } else {
    s.object_velocity += linear;
    s.object_angular_velocity += angular;
  }
}

template <int Dof>
void CooperativePlant<Dof>::project(State& s) noexcept {
  const std::size_t n = agents_.size();
  bool built_at_s = false;  // the last buildMobility saw s as it is now: no need for another
  for (int iteration = 0; iteration < 4; ++iteration) {
    buildMobility(s);
    double worst = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      // buildMobility evaluated the arm at these joint angles: its tip is the one to correct.
      const Vec3 tip = config_.agents[i].base_frame.pointToWorld(agents_[i].arm.tip_position_m);
      const Vec3 phi = attached_[i] != 0 ? Vec3(tip - s.object_position - agents_[i].offset_world)
                                         : Vec3::Zero();
      rhs_.segment<3>(static_cast<Eigen::Index>(3 * i)) = phi;
      worst = std::max(worst, phi.cwiseAbs().maxCoeff());
    }
    if (worst < 1e-15) {
      built_at_s = true;
      break;
    }
    applyCorrection(s, true);
  }
  if (!built_at_s) {
    buildMobility(s);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const AgentWork& w = agents_[i];
    rhs_.segment<3>(static_cast<Eigen::Index>(3 * i)) =
        attached_[i] != 0 ? Vec3(w.world_jacobian * s.arms[i].qdot - s.object_velocity +
                                 skew(w.offset_world) * s.object_angular_velocity)
                          : Vec3::Zero();
  }
  applyCorrection(s, false);
}

template <int Dof>
void CooperativePlant<Dof>::combine(const State& base, const Derivative& d, double h,
                                    State& out) const noexcept {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    out.arms[i].q = base.arms[i].q + h * d.arms[i].q;
    out.arms[i].qdot = base.arms[i].qdot + h * d.arms[i].qdot;
  }
  out.object_position = base.object_position + h * d.object_velocity;
  out.object_orientation =
      detail::addRate(base.object_orientation, d.orientation_rate, h).normalized();
  out.object_velocity = base.object_velocity + h * d.object_acceleration;
  out.object_angular_velocity = base.object_angular_velocity + h * d.object_angular_acceleration;
}

template <int Dof>
void CooperativePlant<Dof>::step(const std::vector<JointValues>& commanded,
                                 const Wrench& external_wrench, double dt) noexcept {
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    agents_[i].saturated_joints =
        config_.torque_limits.saturate(commanded[i], agents_[i].applied_torque);
  }
  const double h = dt / config_.substeps;
  for (int sub = 0; sub < config_.substeps; ++sub) {
    evaluate(state_, external_wrench, k1_);
    combine(state_, k1_, 0.5 * h, stage_);
    evaluate(stage_, external_wrench, k2_);
    combine(state_, k2_, 0.5 * h, stage_);
    evaluate(stage_, external_wrench, k3_);
    combine(state_, k3_, h, stage_);
    evaluate(stage_, external_wrench, k4_);
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      ArmState& a = state_.arms[i];
      a.q += h / 6.0 * (k1_.arms[i].q + 2.0 * k2_.arms[i].q + 2.0 * k3_.arms[i].q + k4_.arms[i].q);
      a.qdot +=
          h / 6.0 *
          (k1_.arms[i].qdot + 2.0 * k2_.arms[i].qdot + 2.0 * k3_.arms[i].qdot + k4_.arms[i].qdot);
    }
    state_.object_position += h / 6.0 *
                              (k1_.object_velocity + 2.0 * k2_.object_velocity +
                               2.0 * k3_.object_velocity + k4_.object_velocity);
    state_.object_orientation =
        detail::addRate(state_.object_orientation,
                        k1_.orientation_rate + 2.0 * k2_.orientation_rate +
                            2.0 * k3_.orientation_rate + k4_.orientation_rate,
                        h / 6.0)
            .normalized();
    state_.object_velocity += h / 6.0 *
                              (k1_.object_acceleration + 2.0 * k2_.object_acceleration +
                               2.0 * k3_.object_acceleration + k4_.object_acceleration);
    state_.object_angular_velocity +=
        h / 6.0 *
        (k1_.object_angular_acceleration + 2.0 * k2_.object_angular_acceleration +
         2.0 * k3_.object_angular_acceleration + k4_.object_angular_acceleration);
    project(state_);
  }
  sense(external_wrench);
}

template <int Dof>
void CooperativePlant<Dof>::sense(const Wrench& external_wrench) noexcept {
  // The accelerations and grasp forces at the new state under the torques being held.
  evaluate(state_, external_wrench, k1_);
  object_.position = state_.object_position;
  object_.orientation = state_.object_orientation;
  object_.linear_velocity = state_.object_velocity;
  object_.angular_velocity = state_.object_angular_velocity;
  object_.linear_acceleration = k1_.object_acceleration;
  object_.angular_acceleration = k1_.object_angular_acceleration;

  const std::size_t n = agents_.size();
  Vec3 force_sum = Vec3::Zero();
  Vec3 torque_sum = Vec3::Zero();
  Mat3 sum_skew = Mat3::Zero();
  Mat3 sum_skew_skew_t = Mat3::Zero();
  std::size_t holding = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const AgentWork& w = agents_[i];
    AgentMeasurement& m = sensed_[i];
    const ArmState& a = state_.arms[i];
    const Mat3& base = config_.agents[i].base_frame.rotation();
    m.q_rad = a.q;
    m.qdot_rad_s = a.qdot;
    m.qddot_rad_s2 = k1_.arms[i].qdot;
    // evaluate() above left the arm's terms at this state in w.arm.
    m.tip.position = config_.agents[i].base_frame.pointToWorld(w.arm.tip_position_m);
    m.tip.linear_velocity = w.world_jacobian * a.qdot;
    m.tip.linear_acceleration =
        w.world_jacobian * k1_.arms[i].qdot + base.transpose() * (w.arm.jacobian_dot * a.qdot);
    // The tip turns freely about the grasp point, so its frame is the grasp frame.
    m.tip.orientation = state_.object_orientation * config_.agents[i].grasp.relative_orientation;
    m.tip.angular_velocity = object_.angular_velocity;
    m.tip.angular_acceleration = object_.angular_acceleration;

    if (attached_[i] == 0) {
      continue;
    }
    ++holding;
    const Vec3 f = -w.lambda;
    const Mat3 s = skew(w.offset_world);
    force_sum += f;
    torque_sum += s * f;
    sum_skew += s;
    sum_skew_skew_t += s * s.transpose();
  }
  // f_int = f - G^+ G f with G = [I ...; S(d_i) ...] (6 x 3N): G G^T is 6 x 6.
  Mat6 ggt;
  ggt << static_cast<double>(holding) * Mat3::Identity(), sum_skew.transpose(), sum_skew,
      sum_skew_skew_t;
  Vec6 moved;
  moved << force_sum, torque_sum;
  const Vec6 y = ggt.completeOrthogonalDecomposition().solve(moved);
  for (std::size_t i = 0; i < n; ++i) {
    if (attached_[i] == 0) {
      internal_force_[i].setZero();
      continue;
    }
    const Vec3 f = -agents_[i].lambda;
    const Vec3 transmitted = y.head<3>() + skew(agents_[i].offset_world).transpose() * y.tail<3>();
    internal_force_[i] = f - transmitted;
  }
}

template <int Dof>
double CooperativePlant<Dof>::constraintViolation() const noexcept {
  double worst = 0.0;
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    if (attached_[i] == 0) {
      continue;
    }
    const Vec3 tip = config_.agents[i].base_frame.pointToWorld(arm_.tipPosition(state_.arms[i].q));
    const Vec3 phi = tip - state_.object_position -
                     state_.object_orientation * config_.agents[i].grasp.offset_object_m;
    worst = std::max(worst, phi.cwiseAbs().maxCoeff());
  }
  return worst;
}

template <int Dof>
void CooperativePlant<Dof>::releaseGrasp(std::size_t i) noexcept {
  attached_[i] = 0;
  mobility_current_ = false;
  agents_[i].lambda.setZero();
  internal_force_[i].setZero();
}

template <int Dof>
double CooperativePlant<Dof>::totalEnergy() const noexcept {
  double energy = 0.0;
  for (const ArmState& a : state_.arms) {
    energy += 0.5 * a.qdot.dot(arm_.inertia(a.q) * a.qdot) + arm_.potentialEnergy(a.q);
  }
  const ObjectParameters& obj = config_.object;
  const Mat3 rotation = state_.object_orientation.toRotationMatrix();
  const Mat3 inertia_world = rotation * obj.inertia_body_kg_m2 * rotation.transpose();
  energy +=
      0.5 * obj.mass_kg * state_.object_velocity.squaredNorm() +
      0.5 * state_.object_angular_velocity.dot(inertia_world * state_.object_angular_velocity) -
      obj.mass_kg * obj.gravity_m_s2.dot(state_.object_position);
  return energy;
}

}  // namespace coop
