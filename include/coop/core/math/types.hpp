#pragma once
// Fixed-size Eigen aliases shared by every room of the core. Fixed sizes keep the control path
// free of heap allocation.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace coop {

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Quat = Eigen::Quaterniond;  // Hamilton product; the paper's xi = [eta, eps] is (w, x, y, z)

/// The most joints an arm may have (a 7-DOF arm); the wire's MAX_JOINTS is checked against it.
constexpr int kMaxJoints = 7;
/// Joint angles, rates or torques of any arm kind outside its own model and plant: the length is
/// the arm's joint count, set at run time, and the storage is inline (no heap), so records,
/// command holds and codecs serve every arm kind with one type.
using JointValues = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;

/// The paper's full Cartesian state X = {x, xdot, xddot} of a tip, a reference or the object.
/// Angular quantities are in the same frame as the linear ones (world-fixed axes).
struct CartesianState {
  Vec3 position = Vec3::Zero();              // p [m]
  Quat orientation = Quat::Identity();       // xi, unit quaternion
  Vec3 linear_velocity = Vec3::Zero();       // pdot [m/s]
  Vec3 angular_velocity = Vec3::Zero();      // omega [rad/s]
  Vec3 linear_acceleration = Vec3::Zero();   // pddot [m/s^2]
  Vec3 angular_acceleration = Vec3::Zero();  // omegadot [rad/s^2]

  /// xdot = [pdot; omega]
  Vec6 twist() const noexcept {
    Vec6 v;
    v << linear_velocity, angular_velocity;
    return v;
  }
  /// xddot = [pddot; omegadot]
  Vec6 acceleration() const noexcept {
    Vec6 a;
    a << linear_acceleration, angular_acceleration;
    return a;
  }
};

/// A wrench h = [F; tau]: force [N] and torque [N m].
using Wrench = Vec6;

}  // namespace coop
