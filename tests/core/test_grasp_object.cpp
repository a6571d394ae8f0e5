// Grasp matrix and load distribution (II.E, Eq. 4), object dynamics (Eq. 3), state constraints
// (II.D) and the decentralized estimates (II.G, II.H).

#include <gtest/gtest.h>

#include <Eigen/QR>

#include "coop/core/control/decentralized_estimates.hpp"
#include "coop/core/math/quaternion.hpp"
#include "coop/core/model/grasp.hpp"
#include "coop/core/model/object.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

std::vector<GraspGeometry> asymmetricGrasps() {
  std::vector<GraspGeometry> g(4);
  g[0].offset_object_m = Vec3(0.1, 0.0, 0.02);
  g[1].offset_object_m = Vec3(-0.03, 0.07, 0.0);
  g[2].offset_object_m = Vec3(0.0, -0.05, -0.04);
  g[3].offset_object_m = Vec3(0.02, 0.01, 0.09);
  g[1].relative_orientation = quaternionFromZyx(0.5, 0.0, 0.2);
  return g;
}

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& m) {
  return m.completeOrthogonalDecomposition().pseudoInverse();
}

CartesianState movingObject() {
  CartesianState o;
  o.position = Vec3(0.01, -0.02, 0.06);
  o.orientation = quaternionFromZyx(0.35, 0.35, 0.35);
  o.linear_velocity = Vec3(0.02, -0.01, 0.005);
  o.angular_velocity = Vec3(0.3, -0.2, 0.4);
  o.linear_acceleration = Vec3(-0.1, 0.05, 0.2);
  o.angular_acceleration = Vec3(1.0, 0.5, -0.7);
  return o;
}

Wrench someWrench() {
  Wrench h;
  h << 0.4, -1.1, 2.3, 0.03, -0.05, 0.02;
  return h;
}

TEST(GraspMatrix, TimesItsPseudoInverseIsTheIdentity) {
  const Quat orientation = quaternionFromZyx(0.35, 0.35, 0.35);
  for (const auto& grasps : {test::paperGrasps(), asymmetricGrasps()}) {
    const Eigen::MatrixXd g = graspMatrix(orientation, grasps);
    EXPECT_LE((g * pseudoInverse(g) - Eigen::MatrixXd::Identity(6, 6)).cwiseAbs().maxCoeff(),
              1e-12);
  }
}

TEST(LoadDistribution, MatchesThePseudoInverseSumsBackAndHasNoInternalPart) {
  const Quat orientation = quaternionFromZyx(0.35, 0.35, 0.35);
  const Wrench h = someWrench();
  for (const auto& grasps : {test::paperGrasps(), asymmetricGrasps()}) {
    const Eigen::MatrixXd g = graspMatrix(orientation, grasps);
    const Eigen::VectorXd expected = pseudoInverse(g) * h;
    Eigen::VectorXd shares(6 * static_cast<Eigen::Index>(grasps.size()));
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      shares.segment<6>(6 * static_cast<Eigen::Index>(i)) =
          distributeWrench(orientation, grasps, h, i);
    }
    EXPECT_LE((shares - expected).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((g * shares - h).cwiseAbs().maxCoeff(), 1e-12);  // sums back to h_o
    // The null-space (internal) component (I - G^+ G) shares is zero.
    const Eigen::MatrixXd projector =
        Eigen::MatrixXd::Identity(shares.size(), shares.size()) - pseudoInverse(g) * g;
    EXPECT_LE((projector * shares).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(LoadDistribution, TranslationalFormAgreesWithTheSixDimensionalOneOnForces) {
  // For the paper's symmetric grasps a pure force splits equally in both forms; for any grasp
  // the forces of both forms sum to the object force.
  const Quat orientation = quaternionFromZyx(0.35, 0.35, 0.35);
  Wrench h = Wrench::Zero();
  h.head<3>() = Vec3(0.3, -0.7, 1.5);
  const auto grasps = test::paperGrasps();
  const Eigen::MatrixXd gt = translationalGraspMatrix(3);
  const Eigen::VectorXd translational = pseudoInverse(gt) * h.head<3>();
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 force6 = distributeWrench(orientation, grasps, h, i).head<3>();
    EXPECT_LE((force6 - distributeForce(3, h.head<3>())).norm(), 1e-13);
    EXPECT_LE((translational.segment<3>(3 * static_cast<Eigen::Index>(i)) - force6).norm(), 1e-13);
  }
  const auto uneven = asymmetricGrasps();
  Vec3 sum = Vec3::Zero();
  for (std::size_t i = 0; i < uneven.size(); ++i) {
    sum += distributeWrench(orientation, uneven, h, i).head<3>();
  }
  EXPECT_LE((sum - 4 * distributeForce(4, h.head<3>())).norm(), 1e-13);
}

TEST(ObjectDynamics, RequiredWrenchIsEquationThree) {
  ObjectParameters object;
  object.mass_kg = 0.1;
  object.inertia_body_kg_m2 = Vec3(1e-4, 2e-4, 3e-4).asDiagonal();
  const CartesianState o = movingObject();
  const Wrench expected =
      objectMassMatrix(object, o.orientation) * o.acceleration() +
      objectCoriolisMatrix(object, o.orientation, o.angular_velocity) * o.twist() +
      objectGravityWrench(object);
  EXPECT_LE((requiredObjectWrench(object, o) - expected).norm(), 1e-15);
  // At rest the grasps carry the weight, upwards.
  CartesianState rest;
  EXPECT_NEAR(requiredObjectWrench(object, rest)(2), 0.1 * 9.81, 1e-15);
}

TEST(StateConstraints, GraspPointStateIsTheRigidBodyMotionOfTheGraspPoint) {
  // Velocities and accelerations of II.D equal the finite-difference derivatives of the grasp
  // point of a rigidly moving object.
  const CartesianState o = movingObject();
  const GraspGeometry grasp = asymmetricGrasps()[1];
  auto pointAt = [&](double t) {
    // Orientation at t: integrate omega(t) = omega + t omegadot with a fine midpoint step.
    Quat xi = o.orientation;
    const int steps = 2000;
    for (int k = 0; k < steps; ++k) {
      const double tk = (k + 0.5) * t / steps;
      xi = integrateOrientation(xi, o.angular_velocity + tk * o.angular_acceleration, t / steps);
    }
    const Vec3 p = o.position + t * o.linear_velocity + 0.5 * t * t * o.linear_acceleration;
    return Vec3(p + xi * grasp.offset_object_m);
  };
  const CartesianState s = graspPointState(o, grasp);
  EXPECT_LE((s.position - pointAt(0.0)).norm(), 1e-15);
  const double h = 1e-4;
  const Vec3 velocity = (pointAt(h) - pointAt(-h)) / (2 * h);
  const Vec3 acceleration = (pointAt(h) - 2 * pointAt(0.0) + pointAt(-h)) / (h * h);
  EXPECT_LE((s.linear_velocity - velocity).norm(), 1e-8);
  EXPECT_LE((s.linear_acceleration - acceleration).norm(), 1e-4);
  EXPECT_LE(orientationError(s.orientation, o.orientation * grasp.relative_orientation).norm(),
            1e-16);
}

TEST(DecentralizedEstimates, ReferenceFromANeighbourReproducesTheCentralizedConstraint) {
  // II.G: if agent j's reference is exactly its constrained desired state, agent i's estimate
  // is exactly its own (II.D).
  const CartesianState o = movingObject();
  const auto grasps = asymmetricGrasps();
  for (std::size_t j = 0; j < grasps.size(); ++j) {
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      const CartesianState expected = graspPointState(o, grasps[i]);
      const CartesianState est =
          estimateReferenceFromNeighbour(graspPointState(o, grasps[j]), grasps[j], grasps[i]);
      EXPECT_LE((est.position - expected.position).norm(), 1e-15);
      EXPECT_LE((est.twist() - expected.twist()).norm(), 1e-15);
      EXPECT_LE((est.acceleration() - expected.acceleration()).norm(), 1e-14);
      EXPECT_LE(orientationError(est.orientation, expected.orientation).norm(), 1e-15);
    }
  }
}

TEST(DecentralizedEstimates, ObjectAndLoadShareFromANeighbourReproduceTheCentralizedOnes) {
  // II.H: the object state inferred from any agent's measured grasp state is the object's, so
  // the load share h~_di^j equals h_di.
  ObjectParameters object;
  object.mass_kg = 0.1;
  object.inertia_body_kg_m2 = Vec3(1e-4, 2e-4, 3e-4).asDiagonal();
  const CartesianState o = movingObject();
  const auto grasps = asymmetricGrasps();
  const Wrench h_o = requiredObjectWrench(object, o);
  for (std::size_t j = 0; j < grasps.size(); ++j) {
    const CartesianState est =
        estimateObjectFromNeighbour(graspPointState(o, grasps[j]), grasps[j]);
    EXPECT_LE((est.position - o.position).norm(), 1e-15);
    EXPECT_LE((est.twist() - o.twist()).norm(), 1e-15);
    EXPECT_LE((est.acceleration() - o.acceleration()).norm(), 1e-14);
    EXPECT_LE(orientationError(est.orientation, o.orientation).norm(), 1e-15);
    const Wrench h_est = requiredObjectWrench(object, est);
    for (std::size_t i = 0; i < grasps.size(); ++i) {
      EXPECT_LE((distributeWrench(est.orientation, grasps, h_est, i) -
                 distributeWrench(o.orientation, grasps, h_o, i))
                    .norm(),
                1e-13);
    }
  }
}

}  // namespace
}  // namespace coop
