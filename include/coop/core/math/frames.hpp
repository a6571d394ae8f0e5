#pragma once
// Frame transformations of section II.F: agent frame i from the world frame by
// x_i = R (x_w - Delta), xdot_i = R xdot_w, xi_i = R_q * xi_w.

#include "coop/core/math/types.hpp"

namespace coop {

class FrameTransform {
 public:
  FrameTransform() = default;
  /// rotation_world_to_frame: the paper's wR^i = Rz Ry Rx; origin_in_world_m: wDelta^i.
  FrameTransform(const Quat& rotation_world_to_frame, const Vec3& origin_in_world_m) noexcept
      : rotation_q_(rotation_world_to_frame.normalized()),
        rotation_(rotation_q_.toRotationMatrix()),
        origin_(origin_in_world_m) {}

  Vec3 pointToFrame(const Vec3& p_world) const noexcept { return rotation_ * (p_world - origin_); }
  Vec3 pointToWorld(const Vec3& p_frame) const noexcept {
    return rotation_.transpose() * p_frame + origin_;
  }
  Vec3 vectorToFrame(const Vec3& v_world) const noexcept { return rotation_ * v_world; }
  Vec3 vectorToWorld(const Vec3& v_frame) const noexcept { return rotation_.transpose() * v_frame; }
  Quat orientationToFrame(const Quat& xi_world) const noexcept { return rotation_q_ * xi_world; }
  Quat orientationToWorld(const Quat& xi_frame) const noexcept {
    return rotation_q_.conjugate() * xi_frame;
  }
  Vec6 wrenchToFrame(const Vec6& h_world) const noexcept {
    Vec6 h;
    h << rotation_ * h_world.head<3>(), rotation_ * h_world.tail<3>();
    return h;
  }
  Vec6 wrenchToWorld(const Vec6& h_frame) const noexcept {
    Vec6 h;
    h << rotation_.transpose() * h_frame.head<3>(), rotation_.transpose() * h_frame.tail<3>();
    return h;
  }

  CartesianState stateToFrame(const CartesianState& s) const noexcept {
    CartesianState out;
    out.position = pointToFrame(s.position);
    out.orientation = orientationToFrame(s.orientation);
    out.linear_velocity = rotation_ * s.linear_velocity;
    out.angular_velocity = rotation_ * s.angular_velocity;
    out.linear_acceleration = rotation_ * s.linear_acceleration;
    out.angular_acceleration = rotation_ * s.angular_acceleration;
    return out;
  }
  CartesianState stateToWorld(const CartesianState& s) const noexcept {
    CartesianState out;
    out.position = pointToWorld(s.position);
    out.orientation = orientationToWorld(s.orientation);
    out.linear_velocity = rotation_.transpose() * s.linear_velocity;
    out.angular_velocity = rotation_.transpose() * s.angular_velocity;
    out.linear_acceleration = rotation_.transpose() * s.linear_acceleration;
    out.angular_acceleration = rotation_.transpose() * s.angular_acceleration;
    return out;
  }

  const Mat3& rotation() const noexcept { return rotation_; }
  const Quat& rotationQuaternion() const noexcept { return rotation_q_; }
  const Vec3& origin() const noexcept { return origin_; }

 private:
  Quat rotation_q_ = Quat::Identity();
  Mat3 rotation_ = Mat3::Identity();
  Vec3 origin_ = Vec3::Zero();
};

}  // namespace coop
