#pragma once
// Dynamics of the carried rigid object, Eq. (3): M_o xddot_o + C_o xdot_o + G_o = h_o + h_e.

#include "coop/core/math/quaternion.hpp"
#include "coop/core/math/types.hpp"

namespace coop {

struct ObjectParameters {
  double mass_kg = 0.0;                       // m_o
  Mat3 inertia_body_kg_m2 = Mat3::Zero();     // I_o about the centre of mass, object axes
  Vec3 gravity_m_s2 = Vec3(0.0, 0.0, -9.81);  // g, world frame (z up)
};

/// I_o in world axes for the object orientation xi_o.
inline Mat3 objectInertiaWorld(const ObjectParameters& object, const Quat& orientation) noexcept {
  const Mat3 r = orientation.toRotationMatrix();
  return r * object.inertia_body_kg_m2 * r.transpose();
}

/// M_o = diag(m_o I3, I_o) in world axes.
inline Mat6 objectMassMatrix(const ObjectParameters& object, const Quat& orientation) noexcept {
  Mat6 m = Mat6::Zero();
  m.topLeftCorner<3, 3>() = object.mass_kg * Mat3::Identity();
  m.bottomRightCorner<3, 3>() = objectInertiaWorld(object, orientation);
  return m;
}

/// C_o = diag(0, S(omega_o) I_o): C_o xdot_o carries the gyroscopic torque omega x (I omega).
inline Mat6 objectCoriolisMatrix(const ObjectParameters& object, const Quat& orientation,
                                 const Vec3& angular_velocity) noexcept {
  Mat6 c = Mat6::Zero();
  c.bottomRightCorner<3, 3>() = skew(angular_velocity) * objectInertiaWorld(object, orientation);
  return c;
}

/// G_o = [-m_o g; 0].
inline Wrench objectGravityWrench(const ObjectParameters& object) noexcept {
  Wrench g = Wrench::Zero();
  g.head<3>() = -object.mass_kg * object.gravity_m_s2;
  return g;
}

/// The wrench the grasps must apply for the object to follow `state` with no external wrench:
/// h_o = M_o xddot_o + C_o xdot_o + G_o (Eq. 3 with h_e = 0), world frame.
inline Wrench requiredObjectWrench(const ObjectParameters& object,
                                   const CartesianState& state) noexcept {
  const Mat3 inertia = objectInertiaWorld(object, state.orientation);
  Wrench h;
  h.head<3>() = object.mass_kg * (state.linear_acceleration - object.gravity_m_s2);
  h.tail<3>() = inertia * state.angular_acceleration +
                state.angular_velocity.cross(inertia * state.angular_velocity);
  return h;
}

}  // namespace coop
