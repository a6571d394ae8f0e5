#pragma once
// A test-only second arm kind: four joints for a three-coordinate task, so a redundant arm
// (Dof = 4 > TaskDim = 3). A yaw joint q0 about the base's z axis carries a planar chain of three
// pitch joints q1..q3, with point masses at the ends of its links and a rotor inertia on every
// joint. In the chain's vertical plane, link i points at theta_i = q1 + ... + qi from the
// horizontal, so point k sits at reach r_k = sum_{i<=k} l_i cos theta_i and height
// z_k = sum_{i<=k} l_i sin theta_i, and in the base frame at (r_k cos q0, r_k sin q0, z_k).
//
// It exists to show the core serves an arm other than the Phantom Omni; its dC/dq terms come from
// central differences of M, which a test arm can afford and a shipped arm would not.

#include <array>
#include <cmath>

#include "coop/core/model/arm_model.hpp"
#include "coop/core/model/christoffel.hpp"

namespace coop::test {

struct RedundantArmParameters {
  std::array<double, 3> length_m{0.12, 0.10, 0.06};
  std::array<double, 3> point_mass_kg{0.08, 0.06, 0.03};
  double rotor_inertia_kg_m2 = 2e-4;
  double gravity_m_s2 = 9.81;
  /// The tip link's pitch from the horizontal that inverseKinematics picks: the redundancy's
  /// resolution for the starting pose [rad].
  double tip_pitch_rad = -M_PI / 4;
  double min_manipulability_m3 = 1e-6;
  double null_space_damping_n_m_s_rad = 0.02;
};

class RedundantArm final : public ArmModel<4, 3> {
 public:
  explicit RedundantArm(RedundantArmParameters p = {}, double dynamics_scale = 1.0)
      : p_(p), scale_(dynamics_scale) {}

  Vec3 tipPosition(const JointVector& q) const noexcept override { return pointPosition(q, 2); }

  TaskJacobian jacobian(const JointVector& q) const noexcept override {
    return pointJacobian(q, 2);
  }

  TaskJacobian jacobianDot(const JointVector& q, const JointVector& qdot) const noexcept override {
    // The directional derivative of J along qdot, by central differences.
    const double h = 1e-6;
    return (jacobian(q + h * qdot) - jacobian(q - h * qdot)) / (2 * h);
  }

  JointMatrix inertia(const JointVector& q) const noexcept override {
    JointMatrix m = p_.rotor_inertia_kg_m2 * JointMatrix::Identity();
    for (int k = 0; k < 3; ++k) {
      const TaskJacobian j = pointJacobian(q, k);
      m += p_.point_mass_kg[static_cast<std::size_t>(k)] * j.transpose() * j;
    }
    return scale_ * m;
  }

  JointMatrix coriolis(const JointVector& q, const JointVector& qdot) const noexcept override {
    JointMatrix partials[4];
    const double h = 1e-6;
    for (int i = 0; i < 4; ++i) {
      const JointVector step = h * JointVector::Unit(i);
      partials[i] = (inertia(q + step) - inertia(q - step)) / (2 * h);
    }
    return christoffelCoriolis<4>(partials, qdot);
  }

  JointVector gravity(const JointVector& q) const noexcept override {
    JointVector g = JointVector::Zero();
    for (int k = 0; k < 3; ++k) {
      g += p_.point_mass_kg[static_cast<std::size_t>(k)] * p_.gravity_m_s2 *
           pointJacobian(q, k).row(2).transpose();
    }
    return scale_ * g;
  }

  double potentialEnergy(const JointVector& q) const noexcept override {
    double v = 0.0;
    for (int k = 0; k < 3; ++k) {
      v +=
          p_.point_mass_kg[static_cast<std::size_t>(k)] * p_.gravity_m_s2 * pointPosition(q, k).z();
    }
    return scale_ * v;
  }

  /// Yaw towards the point, the tip link at tip_pitch_rad, and the elbow up.
  bool inverseKinematics(const Vec3& position_m, JointVector& q) const noexcept override {
    const double reach = std::hypot(position_m.x(), position_m.y());
    const double phi = p_.tip_pitch_rad;
    const double wrist_r = reach - p_.length_m[2] * std::cos(phi);
    const double wrist_z = position_m.z() - p_.length_m[2] * std::sin(phi);
    const double l1 = p_.length_m[0], l2 = p_.length_m[1];
    const double c2 = (wrist_r * wrist_r + wrist_z * wrist_z - l1 * l1 - l2 * l2) / (2 * l1 * l2);
    if (!(reach > 0.0) || !(std::abs(c2) < 1.0)) {
      return false;
    }
    const double q2 = -std::acos(c2);
    const double q1 =
        std::atan2(wrist_z, wrist_r) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    q << std::atan2(position_m.y(), position_m.x()), q1, q2, phi - q1 - q2;
    return true;
  }

  double minJacobianDeterminant() const noexcept override { return p_.min_manipulability_m3; }
  double nullSpaceDamping() const noexcept override { return p_.null_space_damping_n_m_s_rad; }

 private:
  // Point k (0: end of link 1, 2: the tip) in the base frame.
  Vec3 pointPosition(const JointVector& q, int k) const noexcept {
    double reach = 0.0, height = 0.0, theta = 0.0;
    for (int i = 0; i <= k; ++i) {
      theta += q(i + 1);
      reach += p_.length_m[static_cast<std::size_t>(i)] * std::cos(theta);
      height += p_.length_m[static_cast<std::size_t>(i)] * std::sin(theta);
    }
    return {reach * std::cos(q(0)), reach * std::sin(q(0)), height};
  }

  // d(point k)/dq: the yaw column turns the reach; pitch joint j moves the links j..k.
  TaskJacobian pointJacobian(const JointVector& q, int k) const noexcept {
    double theta[3];
    double angle = 0.0;
    for (int i = 0; i < 3; ++i) {
      angle += q(i + 1);
      theta[i] = angle;
    }
    TaskJacobian j = TaskJacobian::Zero();
    const double s0 = std::sin(q(0)), c0 = std::cos(q(0));
    for (int joint = 0; joint <= k; ++joint) {
      double d_reach = 0.0, d_height = 0.0;
      for (int i = joint; i <= k; ++i) {
        const double l = p_.length_m[static_cast<std::size_t>(i)];
        d_reach -= l * std::sin(theta[i]);
        d_height += l * std::cos(theta[i]);
      }
      j.col(joint + 1) << d_reach * c0, d_reach * s0, d_height;
    }
    double reach = 0.0;  // signed: negative past the yaw axis
    for (int i = 0; i <= k; ++i) {
      reach += p_.length_m[static_cast<std::size_t>(i)] * std::cos(theta[i]);
    }
    j.col(0) << -reach * s0, reach * c0, 0.0;
    return j;
  }

  RedundantArmParameters p_;
  double scale_;
};

}  // namespace coop::test
