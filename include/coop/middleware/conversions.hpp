#pragma once
// Core types <-> IDL types, at the boundary only. Quaternions: the core's Eigen (w, x, y, z)
// becomes the ROS-shaped msg::Quaternion (x, y, z, w).

#include <cmath>
#include <cstdint>

#include "coop/core/math/types.hpp"
#include "coop/msg/geometry.h"
#include "coop/msg/header.h"

namespace coop::dds {

inline void toMsg(const Vec3& v, msg::Vector3& m) noexcept {
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
}
inline Vec3 fromMsg(const msg::Vector3& m) noexcept {
  return {m.x(), m.y(), m.z()};
}

inline void toMsg(const CartesianState& s, msg::CartesianState& m) noexcept {
  m.pose().position().x(s.position.x());
  m.pose().position().y(s.position.y());
  m.pose().position().z(s.position.z());
  m.pose().orientation().x(s.orientation.x());
  m.pose().orientation().y(s.orientation.y());
  m.pose().orientation().z(s.orientation.z());
  m.pose().orientation().w(s.orientation.w());
  toMsg(s.linear_velocity, m.twist().linear());
  toMsg(s.angular_velocity, m.twist().angular());
  toMsg(s.linear_acceleration, m.accel().linear());
  toMsg(s.angular_acceleration, m.accel().angular());
}

inline CartesianState fromMsg(const msg::CartesianState& m) noexcept {
  CartesianState s;
  const msg::Point& p = m.pose().position();
  s.position = Vec3(p.x(), p.y(), p.z());
  const msg::Quaternion& q = m.pose().orientation();
  s.orientation = Quat(q.w(), q.x(), q.y(), q.z());
  s.linear_velocity = fromMsg(m.twist().linear());
  s.angular_velocity = fromMsg(m.twist().angular());
  s.linear_acceleration = fromMsg(m.accel().linear());
  s.angular_acceleration = fromMsg(m.accel().angular());
  return s;
}

inline void toMsg(const Wrench& h, msg::Wrench& m) noexcept {
  toMsg(Vec3(h.head<3>()), m.force());
  toMsg(Vec3(h.tail<3>()), m.torque());
}
inline Wrench fromMsg(const msg::Wrench& m) noexcept {
  Wrench h;
  h << fromMsg(m.force()), fromMsg(m.torque());
  return h;
}

/// Seconds to the builtin_interfaces Time shape.
inline void toMsg(double seconds, msg::Time& m) noexcept {
  const double whole = std::floor(seconds);
  m.sec(static_cast<int32_t>(whole));
  m.nanosec(static_cast<uint32_t>(std::llround((seconds - whole) * 1e9) % 1000000000));
}
inline double fromMsg(const msg::Time& m) noexcept {
  return m.sec() + 1e-9 * m.nanosec();
}

/// True when every number of a state is finite: a sample from the wire is checked before the
/// control law sees it.
inline bool isFinite(const CartesianState& s) noexcept {
  return s.position.allFinite() && s.orientation.coeffs().allFinite() &&
         s.linear_velocity.allFinite() && s.angular_velocity.allFinite() &&
         s.linear_acceleration.allFinite() && s.angular_acceleration.allFinite() &&
         std::abs(s.orientation.norm() - 1.0) < 1e-6;
}

}  // namespace coop::dds
