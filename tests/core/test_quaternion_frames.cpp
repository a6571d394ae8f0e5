// Quaternion algebra, the orientation error E of Eq. (5), sign-preserving powers and the frame
// transforms of section II.F.

#include <gtest/gtest.h>

#include <cmath>

#include "coop/core/math/frames.hpp"
#include "coop/core/math/quaternion.hpp"
#include "coop/core/math/sig_power.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(OrientationError, VanishesAtEqualOrientationsAndAtTheAntipodalQuaternion) {
  const Quat xi = quaternionFromZyx(0.3, -0.2, 0.7);
  EXPECT_LE(orientationError(xi, xi).norm(), 1e-16);
  const Quat minus(-xi.w(), -xi.x(), -xi.y(), -xi.z());
  EXPECT_LE(orientationError(xi, minus).norm(), 1e-16);
}

TEST(OrientationError, ChangesSignWithTheErrorAndIsHalfTheRotationVectorWhenSmall) {
  const Quat base = quaternionFromZyx(0.4, 0.1, -0.3);
  for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, -2, 0.5)}) {
    const Vec3 unit = axis.normalized();
    const double angle = 1e-4;
    const Quat ahead = Quat(Eigen::AngleAxisd(angle, unit)) * base;
    const Vec3 e_ahead = orientationError(ahead, base);
    const Vec3 e_behind = orientationError(base, ahead);
    EXPECT_LE((e_ahead + e_behind).norm(), 1e-15);
    EXPECT_LE((e_ahead - 0.5 * angle * unit).norm(), 1e-10) << e_ahead.transpose();
  }
}

TEST(QuaternionRateMatrix, MapsTheQuaternionRateToTheAngularVelocity) {
  // omega = 2 E(xi)^T xidot (section II.B), checked against a finite difference.
  const Quat xi = quaternionFromZyx(0.2, 0.5, -0.1);
  const Vec3 omega(0.3, -1.2, 0.8);
  const double h = 1e-7;
  const Quat ahead = integrateOrientation(xi, omega, h);
  const Quat behind = integrateOrientation(xi, omega, -h);
  const Eigen::Vector4d xidot(
      (ahead.w() - behind.w()) / (2 * h), (ahead.x() - behind.x()) / (2 * h),
      (ahead.y() - behind.y()) / (2 * h), (ahead.z() - behind.z()) / (2 * h));
  EXPECT_LE((2.0 * quaternionRateMatrix(xi).transpose() * xidot - omega).norm(), 1e-7);
}

TEST(Quaternion, PaperCaseThreeRotationRoundsToThePrintedValue) {
  // Section IV.B: 20 degrees about each axis gives xi_o = [0.96, 0.14, 0.20, 0.14].
  const Quat xi = quaternionFromZyx(20 * kDeg, 20 * kDeg, 20 * kDeg);
  EXPECT_NEAR(xi.w(), 0.96, 0.005);
  EXPECT_NEAR(xi.x(), 0.14, 0.005);
  EXPECT_NEAR(xi.y(), 0.20, 0.005);
  EXPECT_NEAR(xi.z(), 0.14, 0.005);
}

TEST(SigPower, KeepsTheSignAndIsZeroAtZero) {
  EXPECT_EQ(sigPower(0.0, 1.0 / 3.0), 0.0);
  EXPECT_NEAR(sigPower(8.0, 1.0 / 3.0), 2.0, 1e-15);
  EXPECT_NEAR(sigPower(-8.0, 1.0 / 3.0), -2.0, 1e-15);
  EXPECT_NEAR(sigPower(-0.25, 5.0 / 3.0), -std::pow(0.25, 5.0 / 3.0), 1e-15);
  const Vec3 v = sigPower(Vec3(-27.0, 0.0, 1.0), 1.0 / 3.0);
  EXPECT_LE((v - Vec3(-3.0, 0.0, 1.0)).norm(), 1e-14);
}

TEST(FrameTransform, RoundTripsPointsVectorsOrientationsStatesAndWrenches) {
  const FrameTransform t(quaternionFromZyx(-2 * M_PI / 3, 0.1, 0.2), Vec3(0.0866, 0.05, 0.01));
  const Vec3 p(0.3, -0.2, 0.5);
  EXPECT_LE((t.pointToWorld(t.pointToFrame(p)) - p).norm(), 1e-15);
  EXPECT_LE((t.vectorToWorld(t.vectorToFrame(p)) - p).norm(), 1e-15);
  const Quat xi = quaternionFromZyx(0.3, 0.2, 0.1);
  EXPECT_LE(orientationError(t.orientationToWorld(t.orientationToFrame(xi)), xi).norm(), 1e-15);
  Wrench h;
  h << 1, 2, 3, 4, 5, 6;
  EXPECT_LE((t.wrenchToWorld(t.wrenchToFrame(h)) - h).norm(), 1e-14);
  CartesianState s;
  s.position = p;
  s.orientation = xi;
  s.linear_velocity = Vec3(1, 2, 3);
  s.angular_velocity = Vec3(-1, 0.5, 2);
  s.linear_acceleration = Vec3(0.1, 0.2, -0.3);
  s.angular_acceleration = Vec3(3, 2, 1);
  const CartesianState back = t.stateToWorld(t.stateToFrame(s));
  EXPECT_LE((back.position - s.position).norm(), 1e-15);
  EXPECT_LE((back.twist() - s.twist()).norm(), 1e-14);
  EXPECT_LE((back.acceleration() - s.acceleration()).norm(), 1e-14);
  EXPECT_LE(orientationError(back.orientation, s.orientation).norm(), 1e-15);
  // A frame's own rotation is a consistent pair: the quaternion rotates like the matrix.
  EXPECT_LE((t.orientationToFrame(Quat::Identity()) * p - t.vectorToFrame(p)).norm(), 1e-15);
}

TEST(FrameTransform, PaperBasesSeeTheNominalGraspAtTheSamePoint) {
  // Section IV.A bases and grasps with docs/model.md section 3 frames: every agent sees its grasp
  // on the object at (0, 0.05, 0.06) m, so one nominal joint configuration serves all three.
  const double r = 0.05;
  const Vec3 bases[3] = {Vec3(0, -2 * r, 0), Vec3(std::sqrt(3.0) * r, r, 0),
                         Vec3(-std::sqrt(3.0) * r, r, 0)};
  const double yaw[3] = {0.0, -2 * M_PI / 3, 2 * M_PI / 3};
  const auto grasps = test::paperGrasps();
  const Vec3 object(0.0, 0.0, 0.06);
  for (int i = 0; i < 3; ++i) {
    const FrameTransform t(quaternionFromZyx(yaw[i], 0, 0), bases[i]);
    const Vec3 seen = t.pointToFrame(object + grasps[static_cast<std::size_t>(i)].offset_object_m);
    EXPECT_LE((seen - Vec3(0.0, 0.05, 0.06)).norm(), 1e-15) << "agent " << i;
  }
}

}  // namespace
}  // namespace coop
