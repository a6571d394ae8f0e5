#pragma once
// The task-space view of a Cartesian state for a controller of dimension TaskDim: 3 for the
// translational task of the paper's 3-DOF arms, 6 for position and orientation.

#include <Eigen/Core>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/math/types.hpp"

namespace coop {

template <int TaskDim>
using TaskVector = Eigen::Matrix<double, TaskDim, 1>;

/// e = [p - p_ref; E(xi, xi_ref)] (Eq. 7), truncated to the task.
template <int TaskDim>
TaskVector<TaskDim> taskPoseError(const CartesianState& actual,
                                  const CartesianState& reference) noexcept {
  static_assert(TaskDim == 3 || TaskDim == 6, "tasks are translational (3) or full (6)");
  TaskVector<TaskDim> e;
  e.template head<3>() = actual.position - reference.position;
  if constexpr (TaskDim == 6) {
    e.template tail<3>() = orientationError(actual.orientation, reference.orientation);
  }
  return e;
}

template <int TaskDim>
TaskVector<TaskDim> taskVelocity(const CartesianState& s) noexcept {
  if constexpr (TaskDim == 6) {
    return s.twist();
  } else {
    return s.linear_velocity;
  }
}

template <int TaskDim>
TaskVector<TaskDim> taskAcceleration(const CartesianState& s) noexcept {
  if constexpr (TaskDim == 6) {
    return s.acceleration();
  } else {
    return s.linear_acceleration;
  }
}

template <int TaskDim>
TaskVector<TaskDim> taskWrench(const Wrench& h) noexcept {
  return h.template head<TaskDim>();
}

}  // namespace coop
