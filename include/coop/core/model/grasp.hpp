#pragma once
// Rigid grasps (Assumption 1): the state constraints of section II.D and the load distribution
// of section II.E by the Moore-Penrose inverse of the grasp matrix (Eq. 4).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/math/types.hpp"

namespace coop {

/// Where agent i holds the object, constant in the object frame.
struct GraspGeometry {
  Vec3 offset_object_m = Vec3::Zero();           // r_i: centre of mass -> grasp point
  Quat relative_orientation = Quat::Identity();  // delta_xi_i: object -> grasp frame
};

/// The state agent i's grasp point must have for the object to be in `object` (II.D); the
/// offset enters in world axes as R_o r_i (docs/model.md section 1).
inline CartesianState graspPointState(const CartesianState& object,
                                      const GraspGeometry& grasp) noexcept {
  const Vec3 offset = object.orientation * grasp.offset_object_m;
  const Vec3& w = object.angular_velocity;
  CartesianState s;
  s.position = object.position + offset;
  s.linear_velocity = object.linear_velocity + w.cross(offset);
  s.linear_acceleration = object.linear_acceleration + object.angular_acceleration.cross(offset) +
                          w.cross(w.cross(offset));
  s.orientation = object.orientation * grasp.relative_orientation;
  s.angular_velocity = w;
  s.angular_acceleration = object.angular_acceleration;
  return s;
}

/// The 6 x 6N grasp matrix of Eq. (4), G = [I 0 ... ; S(R_o r_1) I ...], for analysis and tests
/// (it allocates; the control path uses distributeWrench below).
Eigen::MatrixXd graspMatrix(const Quat& object_orientation,
                            const std::vector<GraspGeometry>& grasps);

/// The 3 x 3N translational grasp matrix [I3 ... I3] of point contacts that pass force only.
Eigen::MatrixXd translationalGraspMatrix(int agent_count);

/// y = (G G^T)^-1 h_o of Eq. (4), of which agent i's block of G^+ h_o is G_i^T y (G has full
/// row rank, so G^+ = G^T (G G^T)^-1): a 6 x 6 solve, without forming G^+.
inline Vec6 graspSplitMultiplier(const Mat3& rotation, const std::vector<GraspGeometry>& grasps,
                                 const Wrench& object_wrench) noexcept {
  Mat3 sum_skew = Mat3::Zero();
  Mat3 sum_skew_skew_t = Mat3::Zero();
  for (const GraspGeometry& g : grasps) {
    const Mat3 s = skew(rotation * g.offset_object_m);
    sum_skew += s;
    sum_skew_skew_t += s * s.transpose();
  }
  const double n = static_cast<double>(grasps.size());
  Mat6 ggt;
  ggt << n * Mat3::Identity(), -sum_skew, sum_skew, sum_skew_skew_t + n * Mat3::Identity();
  return ggt.ldlt().solve(object_wrench);
}

/// G_i^T y: agent i's block of G^+ h_o.
inline Wrench graspShare(const Mat3& rotation, const GraspGeometry& grasp, const Vec6& y) noexcept {
  const Vec3 offset = rotation * grasp.offset_object_m;
  Wrench share;
  share << y.head<3>() - offset.cross(y.tail<3>()), y.tail<3>();
  return share;
}

/// Agent i's block of G^+ h_o (Eq. 4). The minimum-norm split: no internal (null-space) wrench.
inline Wrench distributeWrench(const Quat& object_orientation,
                               const std::vector<GraspGeometry>& grasps,
                               const Wrench& object_wrench, std::size_t agent) noexcept {
  const Mat3 rotation = object_orientation.toRotationMatrix();
  return graspShare(rotation, grasps[agent], graspSplitMultiplier(rotation, grasps, object_wrench));
}

/// Every agent's block of G^+ h_o at once, one solve for all: `shares` has one entry per grasp.
inline void distributeWrenchToAll(const Quat& object_orientation,
                                  const std::vector<GraspGeometry>& grasps,
                                  const Wrench& object_wrench,
                                  std::vector<Wrench>& shares) noexcept {
  const Mat3 rotation = object_orientation.toRotationMatrix();
  const Vec6 y = graspSplitMultiplier(rotation, grasps, object_wrench);
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    shares[i] = graspShare(rotation, grasps[i], y);
  }
}

/// Agent i's block of the translational form's G^+ F_o = (1/N) F_o.
inline Vec3 distributeForce(std::size_t agent_count, const Vec3& object_force) noexcept {
  return object_force / static_cast<double>(agent_count);
}

}  // namespace coop
