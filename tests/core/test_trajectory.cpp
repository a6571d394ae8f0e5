// The trapezoidal-velocity waypoint trajectory of the leader.

#include <gtest/gtest.h>

#include "coop/core/sim/trajectory.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

TrajectorySpec paperSpec() {
  TrajectorySpec spec;
  spec.waypoints_m = {Vec3(0, 0, 0.06), Vec3(0.02, 0, 0.06), Vec3(-0.02, -0.02, 0.06),
                      Vec3(0, 0.02, 0.06)};
  spec.max_speed_m_s = 0.015;
  spec.max_acceleration_m_s2 = 0.015;
  spec.initial_hold_s = 2.0;
  spec.waypoint_hold_s = 2.0;
  spec.return_to_start = true;
  spec.final_hold_s = 3.0;
  return spec;
}

TEST(Trajectory, IsContinuousAndRespectsItsLimits) {
  const TrajectorySpec spec = paperSpec();
  const WaypointTrajectory trajectory(spec);
  const double dt = 1e-4;
  CartesianState previous = trajectory.sample(0.0);
  for (double t = dt; t <= trajectory.duration() + 1.0; t += dt) {
    const CartesianState s = trajectory.sample(t);
    // Position moves by at most v_max dt and velocity by at most a_max dt in one step.
    EXPECT_LE((s.position - previous.position).norm(), spec.max_speed_m_s * dt * (1 + 1e-9)) << t;
    EXPECT_LE((s.linear_velocity - previous.linear_velocity).norm(),
              spec.max_acceleration_m_s2 * dt * (1 + 1e-9))
        << t;
    EXPECT_LE(s.linear_velocity.norm(), spec.max_speed_m_s * (1 + 1e-12));
    EXPECT_LE(s.linear_acceleration.norm(), spec.max_acceleration_m_s2 * (1 + 1e-12));
    previous = s;
  }
}

TEST(Trajectory, StopsAtEveryWaypointAndReturnsToTheStart) {
  const TrajectorySpec spec = paperSpec();
  const WaypointTrajectory trajectory(spec);
  ASSERT_EQ(trajectory.legs().size(), 4u);
  for (std::size_t k = 0; k < trajectory.legs().size(); ++k) {
    const auto& leg = trajectory.legs()[k];
    const Vec3 target = spec.waypoints_m[(k + 1) % spec.waypoints_m.size()];
    const CartesianState end = trajectory.sample(leg.start_s + leg.duration_s);
    EXPECT_LE((end.position - target).norm(), 1e-15) << "leg " << k;
    EXPECT_LE(end.linear_velocity.norm(), 1e-15);
    // At rest for the whole hold that follows.
    const CartesianState held = trajectory.sample(leg.start_s + leg.duration_s + 1.9);
    EXPECT_LE((held.position - target).norm(), 1e-15);
    EXPECT_EQ(held.linear_velocity.norm(), 0.0);
    // The midpoint lies on the straight segment.
    const CartesianState mid = trajectory.sample(leg.start_s + leg.duration_s / 2);
    const Vec3 along = (leg.to_m - leg.from_m).normalized();
    const Vec3 offset = mid.position - leg.from_m;
    EXPECT_LE((offset - offset.dot(along) * along).norm(), 1e-15);
  }
  // The 2.83 cm legs cruise at the speed limit with 1 s ramps; the 2 cm legs do too.
  EXPECT_NEAR(trajectory.legs()[1].ramp_s, 1.0, 1e-12);
  EXPECT_NEAR(trajectory.legs()[1].duration_s, std::sqrt(0.04 * 0.04 + 0.02 * 0.02) / 0.015 + 1.0,
              1e-12);
  EXPECT_NEAR(
      trajectory.duration(),
      2.0 + 3 * 2.0 + 3.0 +
          [&] {
            double sum = 0.0;
            for (const auto& leg : trajectory.legs())
              sum += leg.duration_s;
            return sum;
          }(),
      1e-12);
}

TEST(Trajectory, ShortLegsAreTriangular) {
  TrajectorySpec spec = paperSpec();
  spec.waypoints_m = {Vec3(0, 0, 0), Vec3(0.005, 0, 0)};  // shorter than v^2 / a = 15 mm
  spec.return_to_start = false;
  const WaypointTrajectory trajectory(spec);
  const auto& leg = trajectory.legs().front();
  EXPECT_NEAR(leg.peak_speed_m_s, std::sqrt(0.005 * 0.015), 1e-15);
  EXPECT_LT(leg.peak_speed_m_s, spec.max_speed_m_s);
  EXPECT_NEAR(trajectory.sample(leg.start_s + leg.ramp_s).linear_velocity.norm(),
              leg.peak_speed_m_s, 1e-15);
}

TEST(Trajectory, RejectsBadSpecifications) {
  auto rejected = [](TrajectorySpec spec, const std::string& needle) {
    test::expectInvalidArgument([&] { WaypointTrajectory t(spec); }, needle);
  };
  TrajectorySpec spec = paperSpec();
  spec.max_speed_m_s = 0.0;
  rejected(spec, "max_speed_m_s: 0");
  spec = paperSpec();
  spec.max_acceleration_m_s2 = -1.0;
  rejected(spec, "max_acceleration_m_s2: -1");
  spec = paperSpec();
  spec.waypoints_m.clear();
  rejected(spec, "waypoints");
  spec = paperSpec();
  spec.waypoints_m[2].x() = NAN;
  rejected(spec, "waypoints[2]");
  spec = paperSpec();
  spec.waypoint_hold_s = -0.5;
  rejected(spec, "waypoint_hold_s: -0.5");
}

}  // namespace
}  // namespace coop
