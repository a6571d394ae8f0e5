#pragma once
// The decentralized estimates of sections II.G and II.H (restored in docs/model.md section 1): what
// agent i can infer of its own reference, and of the object, from one neighbour's data.

#include "coop/core/model/grasp.hpp"
#include "coop/core/model/object.hpp"

namespace coop {

/// II.G: agent i's reference estimated from neighbour j's reference X_rj (world frame).
inline CartesianState estimateReferenceFromNeighbour(const CartesianState& neighbour_reference,
                                                     const GraspGeometry& neighbour_grasp,
                                                     const GraspGeometry& own_grasp) noexcept {
  const Quat object_orientation =
      neighbour_reference.orientation * neighbour_grasp.relative_orientation.conjugate();
  const Vec3& w = neighbour_reference.angular_velocity;
  const Vec3& wd = neighbour_reference.angular_acceleration;
  const Vec3 d = object_orientation * (own_grasp.offset_object_m - neighbour_grasp.offset_object_m);
  CartesianState estimate;
  estimate.position = neighbour_reference.position + d;
  estimate.linear_velocity = neighbour_reference.linear_velocity + w.cross(d);
  estimate.linear_acceleration =
      neighbour_reference.linear_acceleration + wd.cross(d) + w.cross(w.cross(d));
  estimate.orientation = object_orientation * own_grasp.relative_orientation;
  estimate.angular_velocity = w;
  estimate.angular_acceleration = wd;
  return estimate;
}

/// II.H: the object's state estimated from neighbour j's measured grasp-point state X_j.
inline CartesianState estimateObjectFromNeighbour(const CartesianState& neighbour_measured,
                                                  const GraspGeometry& neighbour_grasp) noexcept {
  CartesianState object;
  object.orientation =
      (neighbour_measured.orientation * neighbour_grasp.relative_orientation.conjugate())
          .normalized();
  object.angular_velocity = neighbour_measured.angular_velocity;
  object.angular_acceleration = neighbour_measured.angular_acceleration;
  const Vec3 offset = object.orientation * neighbour_grasp.offset_object_m;
  const Vec3& w = object.angular_velocity;
  object.position = neighbour_measured.position - offset;
  object.linear_velocity = neighbour_measured.linear_velocity - w.cross(offset);
  object.linear_acceleration = neighbour_measured.linear_acceleration -
                               object.angular_acceleration.cross(offset) - w.cross(w.cross(offset));
  return object;
}

}  // namespace coop
