#include "coop/core/model/phantom_omni.hpp"

#include <cmath>

#include "coop/core/model/christoffel.hpp"

namespace coop {

PhantomOmni::PhantomOmni(const PhantomOmniParameters& p, double dynamics_scale) : parameters_(p) {
  const double l1 = p.l1_m, l2 = p.l2_m, l3 = p.l3_m;
  const double ma = p.mass_a_kg, mc = p.mass_c_kg;
  b1_ = (4 * p.inertia_a_yy + 4 * p.inertia_a_zz + 8 * p.inertia_base_yy + 4 * p.inertia_be_yy +
         4 * p.inertia_be_zz + 4 * p.inertia_c_yy + 4 * p.inertia_c_zz + 4 * p.inertia_df_yy +
         4 * p.inertia_df_zz + 4 * l1 * l1 * ma + l2 * l2 * ma + l1 * l1 * mc + 4 * l3 * l3 * mc) /
        8;
  b2_ = (4 * p.inertia_be_yy - 4 * p.inertia_be_zz + 4 * p.inertia_c_yy - 4 * p.inertia_c_zz +
         l1 * l1 * (4 * ma + mc)) /
        8;
  b3_ = (4 * p.inertia_a_yy - 4 * p.inertia_a_zz + 4 * p.inertia_df_yy - 4 * p.inertia_df_zz -
         l2 * l2 * ma - 4 * l3 * l3 * mc) /
        8;
  b4_ = l1 * (l2 * ma + l3 * mc);
  m22_ = (4 * (p.inertia_be_xx + p.inertia_c_xx + l1 * l1 * ma) + l1 * l1 * mc) / 4;
  m33_ = (4 * p.inertia_a_xx + 4 * p.inertia_df_xx + l2 * l2 * ma + 4 * l3 * l3 * mc) / 4;
  gravity_q2_ = p.gravity_m_s2 * (2 * l1 * ma + 2 * p.l5_m * p.mass_be_kg + l1 * mc) / 2;
  gravity_q3_ = p.gravity_m_s2 * (l2 * ma + 2 * l3 * mc - 2 * p.l6_m * p.mass_df_kg) / 2;

  b1_ *= dynamics_scale;
  b2_ *= dynamics_scale;
  b3_ *= dynamics_scale;
  b4_ *= dynamics_scale;
  m22_ *= dynamics_scale;
  m33_ *= dynamics_scale;
  gravity_q2_ *= dynamics_scale;
  gravity_q3_ *= dynamics_scale;
}

Vec3 PhantomOmni::tipPosition(const JointVector& q) const noexcept {
  return tipAt(trig(q));
}

Vec3 PhantomOmni::tipAt(const Trig& t) const noexcept {
  const double l1 = parameters_.l1_m, l2 = parameters_.l2_m;
  const double reach = l1 * t.c2 + l2 * t.s3;
  return {-t.s1 * reach, t.c1 * reach - l1, l2 - l2 * t.c3 + l1 * t.s2};
}

PhantomOmni::Trig PhantomOmni::trig(const JointVector& q) noexcept {
  Trig t{};
  t.s1 = std::sin(q(0));
  t.c1 = std::cos(q(0));
  t.s2 = std::sin(q(1));
  t.c2 = std::cos(q(1));
  t.s3 = std::sin(q(2));
  t.c3 = std::cos(q(2));
  t.cos_2q2 = t.c2 * t.c2 - t.s2 * t.s2;
  t.sin_2q2 = 2 * t.s2 * t.c2;
  t.cos_2q3 = t.c3 * t.c3 - t.s3 * t.s3;
  t.sin_2q3 = 2 * t.s3 * t.c3;
  t.sin_q2_q3 = t.s2 * t.c3 - t.c2 * t.s3;
  t.cos_q2_q3 = t.c2 * t.c3 + t.s2 * t.s3;
  return t;
}

PhantomOmni::TaskJacobian PhantomOmni::jacobianAt(const Trig& t) const noexcept {
  const double l1 = parameters_.l1_m, l2 = parameters_.l2_m;
  const double reach = l1 * t.c2 + l2 * t.s3;
  TaskJacobian j;
  j << -t.c1 * reach, l1 * t.s1 * t.s2, -l2 * t.s1 * t.c3,  //
      -t.s1 * reach, -l1 * t.c1 * t.s2, l2 * t.c1 * t.c3,   //
      0.0, l1 * t.c2, l2 * t.s3;
  return j;
}

PhantomOmni::TaskJacobian PhantomOmni::jacobianDotAt(const Trig& t,
                                                     const JointVector& qd) const noexcept {
  const double l1 = parameters_.l1_m, l2 = parameters_.l2_m;
  const double s1 = t.s1, c1 = t.c1, s2 = t.s2, c2 = t.c2, s3 = t.s3, c3 = t.c3;
  const double reach = l1 * c2 + l2 * s3;
  const double reach_dot = -l1 * s2 * qd(1) + l2 * c3 * qd(2);
  TaskJacobian jd;
  jd << s1 * qd(0) * reach - c1 * reach_dot, l1 * (c1 * s2 * qd(0) + s1 * c2 * qd(1)),
      -l2 * (c1 * c3 * qd(0) - s1 * s3 * qd(2)),  //
      -c1 * qd(0) * reach - s1 * reach_dot, -l1 * (-s1 * s2 * qd(0) + c1 * c2 * qd(1)),
      l2 * (-s1 * c3 * qd(0) - c1 * s3 * qd(2)),  //
      0.0, -l1 * s2 * qd(1), l2 * c3 * qd(2);
  return jd;
}

PhantomOmni::JointMatrix PhantomOmni::inertiaAt(const Trig& t) const noexcept {
  const double m11 = b1_ + b2_ * t.cos_2q2 + b3_ * t.cos_2q3 + b4_ * t.c2 * t.s3;
  const double m23 = -b4_ * t.sin_q2_q3 / 2;
  JointMatrix m;
  m << m11, 0.0, 0.0,  //
      0.0, m22_, m23,  //
      0.0, m23, m33_;
  return m;
}

void PhantomOmni::inertiaPartialsAt(const Trig& t, JointMatrix partials[3]) const noexcept {
  partials[0].setZero();  // M does not depend on q1
  partials[1].setZero();
  partials[1](0, 0) = -2 * b2_ * t.sin_2q2 - b4_ * t.s2 * t.s3;
  partials[1](1, 2) = partials[1](2, 1) = -b4_ * t.cos_q2_q3 / 2;
  partials[2].setZero();
  partials[2](0, 0) = -2 * b3_ * t.sin_2q3 + b4_ * t.c2 * t.c3;
  partials[2](1, 2) = partials[2](2, 1) = b4_ * t.cos_q2_q3 / 2;
}

PhantomOmni::JointVector PhantomOmni::gravityAt(const Trig& t) const noexcept {
  return {0.0, gravity_q2_ * t.c2, gravity_q3_ * t.s3};
}

void PhantomOmni::dynamics(const JointVector& q, const JointVector& qd,
                           Dynamics& out) const noexcept {
  const Trig t = trig(q);
  out.tip_position_m = tipAt(t);
  out.jacobian = jacobianAt(t);
  out.jacobian_dot = jacobianDotAt(t, qd);
  out.inertia = inertiaAt(t);
  JointMatrix partials[3];
  inertiaPartialsAt(t, partials);
  out.coriolis = christoffelCoriolis<3>(partials, qd);
  out.gravity = gravityAt(t);
}

PhantomOmni::TaskJacobian PhantomOmni::jacobian(const JointVector& q) const noexcept {
  return jacobianAt(trig(q));
}

PhantomOmni::TaskJacobian PhantomOmni::jacobianDot(const JointVector& q,
                                                   const JointVector& qd) const noexcept {
  return jacobianDotAt(trig(q), qd);
}

PhantomOmni::JointMatrix PhantomOmni::inertia(const JointVector& q) const noexcept {
  return inertiaAt(trig(q));
}

void PhantomOmni::inertiaPartials(const JointVector& q, JointMatrix partials[3]) const noexcept {
  inertiaPartialsAt(trig(q), partials);
}

PhantomOmni::JointMatrix PhantomOmni::coriolis(const JointVector& q,
                                               const JointVector& qd) const noexcept {
  JointMatrix partials[3];
  inertiaPartialsAt(trig(q), partials);
  return christoffelCoriolis<3>(partials, qd);
}

PhantomOmni::JointVector PhantomOmni::gravity(const JointVector& q) const noexcept {
  return gravityAt(trig(q));
}

double PhantomOmni::potentialEnergy(const JointVector& q) const noexcept {
  return gravity_q2_ * std::sin(q(1)) - gravity_q3_ * std::cos(q(2));
}

bool PhantomOmni::inverseKinematics(const Vec3& p, JointVector& q) const noexcept {
  // The arm is a base yaw q1 carrying a planar two-link chain with absolute link angles
  // theta1 = q2 (upper arm) and theta2 = q3 - pi/2 (forearm): reach R and height Z below.
  const double l1 = parameters_.l1_m, l2 = parameters_.l2_m;
  const double forward = p.y() + l1;
  const double reach = std::hypot(p.x(), forward);
  const double height = p.z() - l2;
  const double distance_sq = reach * reach + height * height;
  const double cos_relative = (distance_sq - l1 * l1 - l2 * l2) / (2 * l1 * l2);
  if (!std::isfinite(cos_relative) || cos_relative < -1.0 || cos_relative > 1.0 || reach < 1e-12) {
    return false;
  }
  // The device's elbow keeps the forearm folded below the upper arm: theta2 - theta1 < 0.
  const double relative = -std::acos(cos_relative);
  const double theta1 =
      std::atan2(height, reach) - std::atan2(l2 * std::sin(relative), l1 + l2 * std::cos(relative));
  const double theta2 = theta1 + relative;
  q << std::atan2(-p.x(), forward), theta1, theta2 + M_PI / 2;
  return true;
}

}  // namespace coop
