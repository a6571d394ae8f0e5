#pragma once
// The leader's desired object trajectory (section IV.A): straight legs through waypoints, each a
// time-optimal trapezoidal velocity profile under a speed and an acceleration limit (triangular
// when a leg is too short to reach the speed limit), stopping at every waypoint.

#include <vector>

#include "coop/core/math/types.hpp"

namespace coop {

struct TrajectorySpec {
  std::vector<Vec3> waypoints_m;        // the object's desired positions, world
  Quat orientation = Quat::Identity();  // held constant (section IV)
  double max_speed_m_s = 0.0;
  double max_acceleration_m_s2 = 0.0;
  double initial_hold_s = 0.0;   // at the first waypoint
  double waypoint_hold_s = 0.0;  // after each leg
  bool return_to_start = false;  // add a last leg back to the first waypoint
  double final_hold_s = 0.0;     // after the last leg
};

class WaypointTrajectory {
 public:
  /// Throws std::invalid_argument naming the field: fewer than one waypoint, non-finite values,
  /// non-positive limits, negative holds.
  explicit WaypointTrajectory(const TrajectorySpec& spec);

  /// The desired object state at time t [s]; before 0 it is the start, after the end the last
  /// waypoint, at rest.
  CartesianState sample(double t_s) const noexcept;

  double duration() const noexcept { return duration_; }
  /// Start and end times of every leg, in order.
  struct Leg {
    double start_s;
    double duration_s;
    double ramp_s;  // acceleration (and deceleration) phase length
    double peak_speed_m_s;
    Vec3 from_m;
    Vec3 to_m;
  };
  const std::vector<Leg>& legs() const noexcept { return legs_; }
  const TrajectorySpec& spec() const noexcept { return spec_; }

 private:
  TrajectorySpec spec_;
  std::vector<Leg> legs_;
  double duration_ = 0.0;
};

}  // namespace coop
