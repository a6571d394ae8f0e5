#pragma once
// Quaternion algebra of the paper (section II.B and III.A), scalar-first notation
// xi = [eta, eps].

#include "coop/core/math/types.hpp"

namespace coop {

/// Skew-symmetric matrix S(v), so that S(a) b = a x b.
inline Mat3 skew(const Vec3& v) noexcept {
  Mat3 s;
  s << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return s;
}

/// The paper's E(xi) in R^{4x3}: omega = 2 E(xi)^T xidot (section II.B).
inline Eigen::Matrix<double, 4, 3> quaternionRateMatrix(const Quat& xi) noexcept {
  Eigen::Matrix<double, 4, 3> e;
  const Vec3 eps = xi.vec();
  e.row(0) = -eps.transpose();
  e.bottomRows<3>() = (xi.w() * Mat3::Identity() - skew(eps));
  return e;
}

/// The orientation error of Eq. (5): E(xi1, xi2) = (eta1 eta2 + eps1^T eps2)
/// (-eta1 eps2 + eta2 eps1 - S(eps1) eps2). It vanishes at xi1 = +-xi2, is odd in the error, and
/// for a small rotation error xi1 = dq * xi2 it is half the rotation vector of dq.
inline Vec3 orientationError(const Quat& xi1, const Quat& xi2) noexcept {
  const double eta1 = xi1.w();
  const double eta2 = xi2.w();
  const Vec3 eps1 = xi1.vec();
  const Vec3 eps2 = xi2.vec();
  const double scale = eta1 * eta2 + eps1.dot(eps2);
  return scale * (-eta1 * eps2 + eta2 * eps1 - eps1.cross(eps2));
}

/// Quaternion of the rotation Rz(yaw) Ry(pitch) Rx(roll): the paper's
/// R = Rz Ry Rx convention of section II.F.
inline Quat quaternionFromZyx(double yaw_rad, double pitch_rad, double roll_rad) noexcept {
  return Quat(Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ())) *
         Quat(Eigen::AngleAxisd(pitch_rad, Vec3::UnitY())) *
         Quat(Eigen::AngleAxisd(roll_rad, Vec3::UnitX()));
}

/// Integrates a world-frame angular velocity over dt: xi <- exp(omega dt / 2) * xi.
inline Quat integrateOrientation(const Quat& xi, const Vec3& angular_velocity_rad_s,
                                 double dt_s) noexcept {
  const Vec3 rotation_vector = angular_velocity_rad_s * dt_s;
  const double angle = rotation_vector.norm();
  if (angle < 1e-300) {
    return xi;
  }
  const Quat delta(Eigen::AngleAxisd(angle, rotation_vector / angle));
  return (delta * xi).normalized();
}

}  // namespace coop
