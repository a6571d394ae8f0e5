// The Phantom Omni model against independent reference values and its structural properties.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "coop/core/model/christoffel.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/model/task_space.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

using JV = PhantomOmni::JointVector;
using JM = PhantomOmni::JointMatrix;

PhantomOmni nominalArm() {
  return PhantomOmni(test::shippedArm().parameters);
}

// The device's working region (docs/model.md section 3 bounds, widened): q1 across the front,
// upper arm between horizontal and 60 degrees, forearm at the elbow's usual angles.
std::vector<JV> workspaceGrid() {
  std::vector<JV> grid;
  for (double q1 = -0.8; q1 <= 0.81; q1 += 0.4) {
    for (double q2 = 0.0; q2 <= 1.01; q2 += 0.25) {
      for (double relative = -0.3; relative <= 0.91; relative += 0.3) {
        grid.push_back(JV(q1, q2, q2 + relative));
      }
    }
  }
  return grid;
}

struct ReferencePoint {
  JV q;
  Vec3 p;
  JM m;
  Vec3 g;
  Vec3 c_qd;
  double det_j;
};

// Reference values from an independent implementation of docs/model.md section 3, checked
// against KDL.
std::vector<ReferencePoint> referencePoints() {
  std::vector<ReferencePoint> points(3);
  points[0].q = JV(0.0, 0.0, 0.0);
  points[0].p = Vec3(0.0, 0.0, 0.0);
  points[0].m << 2.833579924999999e-03, 0, 0, 0, 1.686495625000000e-03, 0, 0, 0,
      8.779768750000000e-04;
  points[0].g = Vec3(0.0, -4.192175970000001e-02, 0.0);
  points[0].c_qd = Vec3(2.100532500000001e-04, 2.888232187500001e-04, -1.551529687500000e-04);
  points[0].det_j = 2.460375000000000e-03;

  points[1].q = JV(0.10, 0.35, 0.10);
  points[1].p = Vec3(-1.400591229854393e-02, 4.591947702940830e-03, 4.696564169395245e-02);
  points[1].m << 2.706434156605067e-03, 0, 0, 0, 1.686495625000000e-03, -5.905455193668196e-05, 0,
      -5.905455193668196e-05, 8.779768750000000e-04;
  points[1].g = Vec3(0.0, -3.938015713672492e-02, -7.709440396271734e-03);
  points[1].c_qd = Vec3(5.394691685684107e-04, 3.596889267836370e-04, -1.606005726541823e-04);
  points[1].det_j = 2.477350917256398e-03;

  points[2].q = JV(-0.30, 0.50, 0.80);
  points[2].p = Vec3(6.363044103842484e-02, 7.069991754514807e-02, 1.056670419497001e-01);
  points[2].m << 3.158736753697594e-03, 0, 0, 0, 1.686495625000000e-03, 7.053974982941596e-05, 0,
      7.053974982941596e-05, 8.779768750000000e-04;
  points[2].g = Vec3(0.0, -3.678980527647859e-02, -5.539642147335111e-02);
  points[2].c_qd = Vec3(8.538475900142986e-04, 3.916425787923621e-04, -1.933430722760663e-04);
  points[2].det_j = 3.748880997260324e-03;
  return points;
}

void expectNear(const Eigen::MatrixXd& actual, const Eigen::MatrixXd& expected, double relative,
                const char* what) {
  const double scale = std::max(expected.cwiseAbs().maxCoeff(), 1e-300);
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), relative * scale)
      << what << "\nactual:\n"
      << actual << "\nexpected:\n"
      << expected;
}

TEST(PhantomOmni, MatchesIndependentReferenceValues) {
  const PhantomOmni arm = nominalArm();
  const JV qd(0.4, -0.7, 1.1);
  for (const ReferencePoint& ref : referencePoints()) {
    SCOPED_TRACE(ref.q.transpose());
    EXPECT_LE((arm.tipPosition(ref.q) - ref.p).cwiseAbs().maxCoeff(), 1e-15);
    expectNear(arm.inertia(ref.q), ref.m, 1e-12, "M");
    expectNear(arm.gravity(ref.q), ref.g, 1e-12, "G");
    expectNear(arm.coriolis(ref.q, qd) * qd, ref.c_qd, 1e-12, "C qd");
    EXPECT_NEAR(arm.jacobian(ref.q).determinant(), ref.det_j, 1e-12 * ref.det_j);
  }
}

TEST(PhantomOmni, JacobianIsTheDerivativeOfForwardKinematics) {
  const PhantomOmni arm = nominalArm();
  const double h = 1e-6;
  for (const JV& q : workspaceGrid()) {
    PhantomOmni::TaskJacobian numeric;
    for (int k = 0; k < 3; ++k) {
      JV dq = JV::Zero();
      dq(k) = h;
      numeric.col(k) = (arm.tipPosition(q + dq) - arm.tipPosition(q - dq)) / (2 * h);
    }
    EXPECT_LE((arm.jacobian(q) - numeric).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
  }
}

TEST(PhantomOmni, JacobianDotIsTheTimeDerivativeOfTheJacobian) {
  const PhantomOmni arm = nominalArm();
  const JV qd(0.4, -0.7, 1.1);
  const double h = 1e-6;
  for (const JV& q : workspaceGrid()) {
    const PhantomOmni::TaskJacobian numeric =
        (arm.jacobian(q + h * qd) - arm.jacobian(q - h * qd)) / (2 * h);
    EXPECT_LE((arm.jacobianDot(q, qd) - numeric).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
  }
}

TEST(PhantomOmni, InertiaIsSymmetricPositiveDefiniteOverTheWorkspace) {
  const PhantomOmni arm = nominalArm();
  for (const JV& q : workspaceGrid()) {
    const JM m = arm.inertia(q);
    EXPECT_EQ((m - m.transpose()).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::SelfAdjointEigenSolver<JM> eig(m);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-5) << q.transpose();
  }
}

TEST(PhantomOmni, InertiaPartialsAreTheDerivativesOfM) {
  const PhantomOmni arm = nominalArm();
  const double h = 1e-6;
  for (const JV& q : workspaceGrid()) {
    JM partials[3];
    arm.inertiaPartials(q, partials);
    for (int k = 0; k < 3; ++k) {
      JV dq = JV::Zero();
      dq(k) = h;
      const JM numeric = (arm.inertia(q + dq) - arm.inertia(q - dq)) / (2 * h);
      EXPECT_LE((partials[k] - numeric).cwiseAbs().maxCoeff(), 1e-10) << "k=" << k;
    }
  }
}

TEST(PhantomOmni, MdotMinusTwoCIsSkewSymmetric) {
  // Property 2 in joint space, with Mdot from finite differences along qdot.
  const PhantomOmni arm = nominalArm();
  const double h = 1e-6;
  for (const JV& q : workspaceGrid()) {
    for (const JV& qd : {JV(0.4, -0.7, 1.1), JV(-1.3, 0.2, 0.5), JV(0.0, 2.0, -2.0)}) {
      const JM mdot = (arm.inertia(q + h * qd) - arm.inertia(q - h * qd)) / (2 * h);
      const JM n = mdot - 2 * arm.coriolis(q, qd);
      EXPECT_LE((n + n.transpose()).cwiseAbs().maxCoeff(), 1e-10) << q.transpose();
    }
  }
}

TEST(PhantomOmni, GravityIsTheGradientOfThePotential) {
  const PhantomOmni arm = nominalArm();
  const double h = 1e-6;
  for (const JV& q : workspaceGrid()) {
    JV numeric;
    for (int k = 0; k < 3; ++k) {
      JV dq = JV::Zero();
      dq(k) = h;
      numeric(k) = (arm.potentialEnergy(q + dq) - arm.potentialEnergy(q - dq)) / (2 * h);
    }
    EXPECT_LE((arm.gravity(q) - numeric).cwiseAbs().maxCoeff(), 1e-10) << q.transpose();
  }
}

TEST(PhantomOmni, ModelErrorScaleMultipliesTheDynamicsButNotTheKinematics) {
  const PhantomOmni nominal = nominalArm();
  const PhantomOmni plant(test::shippedArm().parameters,
                          test::shippedArm().plant_model_error_scale);
  ASSERT_EQ(test::shippedArm().plant_model_error_scale, 0.8);
  const JV q(0.1, 0.35, 0.1), qd(0.4, -0.7, 1.1);
  expectNear(plant.inertia(q), 0.8 * nominal.inertia(q), 1e-15, "M");
  expectNear(plant.coriolis(q, qd), 0.8 * nominal.coriolis(q, qd), 1e-15, "C");
  expectNear(plant.gravity(q), 0.8 * nominal.gravity(q), 1e-15, "G");
  EXPECT_EQ(plant.tipPosition(q), nominal.tipPosition(q));
  EXPECT_EQ(plant.jacobian(q), nominal.jacobian(q));
}

TEST(PhantomOmni, InverseKinematicsRoundTripsAndRejectsUnreachablePoints) {
  const PhantomOmni arm = nominalArm();
  // Every grid point has the device's elbow branch (-pi/2 < q3 - q2 < pi/2) and R > 0.
  for (const JV& q : workspaceGrid()) {
    JV solved = JV::Zero();
    ASSERT_TRUE(arm.inverseKinematics(arm.tipPosition(q), solved));
    EXPECT_LE((arm.tipPosition(solved) - arm.tipPosition(q)).norm(), 1e-12);
    EXPECT_LE((solved - q).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
  }
  // The paper's nominal grasp point, seen from every agent's frame (docs/model.md section 3).
  JV nominal = JV::Zero();
  ASSERT_TRUE(arm.inverseKinematics(Vec3(0.0, 0.05, 0.06), nominal));
  EXPECT_GT(nominal(1), 0.15);
  EXPECT_LT(nominal(1), 0.51);
  JV untouched = JV::Constant(7.0);
  EXPECT_FALSE(arm.inverseKinematics(Vec3(0.0, 0.5, 0.0), untouched));  // 0.5 m: out of reach
  EXPECT_EQ(untouched, JV::Constant(7.0));
}

TEST(TaskSpaceDynamics, ReproducesTheJointSpaceDynamicsThroughTheJacobian) {
  // Property 1: with xdot = J qdot and xddot = J qddot + Jdot qdot,
  // Mbar xddot + Cbar xdot + Gbar = J^-T (M qddot + C qdot + G).
  const PhantomOmni arm = nominalArm();
  TaskSpaceDynamics<3> dyn;
  for (const JV& q : workspaceGrid()) {
    const JV qd(0.4, -0.7, 1.1), qdd(-2.0, 3.0, 1.5);
    ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, q, qd, dyn), TaskSpaceStatus::kOk);
    const Vec3 xd = arm.jacobian(q) * qd;
    const Vec3 xdd = arm.jacobian(q) * qdd + arm.jacobianDot(q, qd) * qd;
    const JV tau = arm.inertia(q) * qdd + arm.coriolis(q, qd) * qd + arm.gravity(q);
    const Vec3 u = dyn.inertia * xdd + dyn.coriolis * xd + dyn.gravity;
    EXPECT_LE((arm.jacobian(q).transpose() * u - tau).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((dyn.task_velocity - xd).norm(), 1e-15);
  }
}

TEST(TaskSpaceDynamics, CartesianInertiaIsPositiveAndMbarDotMinusTwoCbarIsSkew) {
  // Property 2 for the Cartesian form of Eq. (2).
  const PhantomOmni arm = nominalArm();
  const double h = 1e-6;
  TaskSpaceDynamics<3> a, b, c;
  for (const JV& q : workspaceGrid()) {
    const JV qd(0.4, -0.7, 1.1);
    ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, q, qd, c), TaskSpaceStatus::kOk);
    ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, q + h * qd, qd, a), TaskSpaceStatus::kOk);
    ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, q - h * qd, qd, b), TaskSpaceStatus::kOk);
    const Mat3 mbar_dot = (a.inertia - b.inertia) / (2 * h);
    const Mat3 n = mbar_dot - 2 * c.coriolis;
    const double scale = c.coriolis.cwiseAbs().maxCoeff();
    EXPECT_LE((n + n.transpose()).cwiseAbs().maxCoeff(), 1e-6 * scale) << q.transpose();
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat3>(c.inertia).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(TaskSpaceDynamics, RefusesASingularConfiguration) {
  const PhantomOmni arm = nominalArm();
  TaskSpaceDynamics<3> dyn;
  // Forearm perpendicular to the upper arm: cos(q2 - q3) = 0, det J = 0.
  const JV singular(0.2, 0.3, 0.3 + M_PI / 2);
  EXPECT_EQ(computeTaskSpaceDynamics<3>(arm, singular, JV::Zero(), dyn),
            TaskSpaceStatus::kSingular);
}

}  // namespace
}  // namespace coop
