#include "coop/core/sim/trajectory.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace coop {
namespace {

void require(bool ok, const char* field, double value, const char* what) {
  if (!ok) {
    std::ostringstream m;
    m << field << ": " << value << " " << what;
    throw std::invalid_argument(m.str());
  }
}

}  // namespace

WaypointTrajectory::WaypointTrajectory(const TrajectorySpec& spec) : spec_(spec) {
  if (spec_.waypoints_m.empty()) {
    throw std::invalid_argument("waypoints: at least one waypoint is needed");
  }
  for (std::size_t k = 0; k < spec_.waypoints_m.size(); ++k) {
    if (!spec_.waypoints_m[k].allFinite()) {
      std::ostringstream m;
      m << "waypoints[" << k << "]: is not finite";
      throw std::invalid_argument(m.str());
    }
  }
  const double v = spec_.max_speed_m_s;
  const double a = spec_.max_acceleration_m_s2;
  require(std::isfinite(v) && v > 0.0, "max_speed_m_s", v, "must be finite and positive");
  require(std::isfinite(a) && a > 0.0, "max_acceleration_m_s2", a, "must be finite and positive");
  require(std::isfinite(spec_.initial_hold_s) && spec_.initial_hold_s >= 0.0, "initial_hold_s",
          spec_.initial_hold_s, "must be finite and non-negative");
  require(std::isfinite(spec_.waypoint_hold_s) && spec_.waypoint_hold_s >= 0.0, "waypoint_hold_s",
          spec_.waypoint_hold_s, "must be finite and non-negative");
  require(std::isfinite(spec_.final_hold_s) && spec_.final_hold_s >= 0.0, "final_hold_s",
          spec_.final_hold_s, "must be finite and non-negative");

  std::vector<Vec3> path = spec_.waypoints_m;
  if (spec_.return_to_start && path.size() > 1) {
    path.push_back(path.front());
  }
  double t = spec_.initial_hold_s;
  for (std::size_t k = 0; k + 1 < path.size(); ++k) {
    const double length = (path[k + 1] - path[k]).norm();
    Leg leg{t, 0.0, 0.0, 0.0, path[k], path[k + 1]};
    if (length > 0.0) {
      if (length >= v * v / a) {  // reaches the speed limit: trapezoid
        leg.ramp_s = v / a;
        leg.peak_speed_m_s = v;
        leg.duration_s = length / v + v / a;
      } else {  // triangle
        leg.peak_speed_m_s = std::sqrt(length * a);
        leg.ramp_s = leg.peak_speed_m_s / a;
        leg.duration_s = 2.0 * leg.ramp_s;
      }
    }
    legs_.push_back(leg);
    t += leg.duration_s;
    t += (k + 2 < path.size()) ? spec_.waypoint_hold_s : 0.0;
  }
  duration_ = t + spec_.final_hold_s;
}

CartesianState WaypointTrajectory::sample(double t) const noexcept {
  CartesianState s;
  s.orientation = spec_.orientation;
  const Vec3* resting = &spec_.waypoints_m.front();
  for (const Leg& leg : legs_) {
    if (t < leg.start_s) {
      break;
    }
    const double tau = t - leg.start_s;
    if (tau >= leg.duration_s) {
      resting = &leg.to_m;
      continue;
    }
    const double length = (leg.to_m - leg.from_m).norm();
    const Vec3 direction = (leg.to_m - leg.from_m) / length;
    const double accel = leg.peak_speed_m_s / leg.ramp_s;
    double distance, speed, acceleration;
    if (tau < leg.ramp_s) {
      distance = 0.5 * accel * tau * tau;
      speed = accel * tau;
      acceleration = accel;
    } else if (tau <= leg.duration_s - leg.ramp_s) {
      distance = 0.5 * accel * leg.ramp_s * leg.ramp_s + leg.peak_speed_m_s * (tau - leg.ramp_s);
      speed = leg.peak_speed_m_s;
      acceleration = 0.0;
    } else {
      const double remaining = leg.duration_s - tau;
      distance = length - 0.5 * accel * remaining * remaining;
      speed = accel * remaining;
      acceleration = -accel;
    }
    s.position = leg.from_m + distance * direction;
    s.linear_velocity = speed * direction;
    s.linear_acceleration = acceleration * direction;
    return s;
  }
  s.position = *resting;
  return s;
}

}  // namespace coop
