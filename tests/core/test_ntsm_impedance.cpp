// NTSM (Eqs. 7, 8) and the impedance baseline on one arm.

#include <gtest/gtest.h>

#include <cmath>

#include "coop/core/control/impedance.hpp"
#include "coop/core/control/ntsm.hpp"
#include "coop/core/sim/single_arm_plant.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

using JV = PhantomOmni::JointVector;

NtsmGains paperNtsm() {
  NtsmGains g;  // section IV.A: alpha = 5/3, beta = 1, kappa = 10, k_s = 200
  g.alpha_numerator = 5;
  g.alpha_denominator = 3;
  g.beta = 1.0;
  g.kappa = 10.0;
  g.switching_sharpness = 200.0;
  return g;
}

// A smooth reference around the paper's nominal grasp point, 1 cm and 1 rad/s.
CartesianState sinusoidalReference(double t) {
  const Vec3 amplitude(0.01, 0.006, -0.008);
  CartesianState r;
  r.position = Vec3(0.0, 0.05, 0.06) + amplitude * std::sin(t);
  r.linear_velocity = amplitude * std::cos(t);
  r.linear_acceleration = -amplitude * std::sin(t);
  return r;
}

struct TrackingRun {
  double sliding_settle_time_s = INFINITY;  // first time |s| stays below the threshold
  double max_sliding_after_settle = 0.0;
  double max_error_in_last_second_m = 0.0;  // after the surface has carried e to zero
};

// Runs NTSM on the nominal, frictionless arm for `duration` seconds; `disturbance` gives a
// task-space acceleration disturbance d(t) [m/s^2], injected as the joint torque J^T Mbar d.
template <typename Disturbance>
TrackingRun runNtsm(double duration, double settle_threshold, Disturbance disturbance) {
  const PhantomOmni arm(test::shippedArm().parameters);
  SingleArmPlant<3> plant(arm, nullptr);
  JV q0;
  EXPECT_TRUE(arm.inverseKinematics(Vec3(0.0, 0.05, 0.06) + Vec3(0.004, -0.003, 0.002), q0));
  plant.reset(q0, JV::Zero());
  NtsmController<3> ntsm(paperNtsm());
  TaskSpaceDynamics<3> dyn;
  TrackingRun run;
  const double dt = 1e-3;
  bool settled = false;
  for (int k = 0; k * dt < duration; ++k) {
    const double t = k * dt;
    EXPECT_EQ(computeTaskSpaceDynamics<3>(arm, plant.q(), plant.qdot(), dyn), TaskSpaceStatus::kOk);
    CartesianState actual;
    actual.position = arm.tipPosition(plant.q());
    const CartesianState reference = sinusoidalReference(t);
    const Vec3 u = ntsm.computeInput(dyn, actual, reference, Vec3::Zero());
    const double s = ntsm.slidingVariable().cwiseAbs().maxCoeff();
    if (!settled && s < settle_threshold) {
      settled = true;
      run.sliding_settle_time_s = t;
    } else if (settled) {
      run.max_sliding_after_settle = std::max(run.max_sliding_after_settle, s);
    }
    if (t >= duration - 1.0) {
      run.max_error_in_last_second_m =
          std::max(run.max_error_in_last_second_m,
                   (actual.position - reference.position).cwiseAbs().maxCoeff());
    }
    const JV tau_disturbance = dyn.jacobian.transpose() * (dyn.inertia * disturbance(t));
    plant.step(dyn.jacobian.transpose() * u, tau_disturbance, dt);
  }
  return run;
}

TEST(Ntsm, DrivesTheSlidingVariableToZeroInFiniteTimeOnTheNominalModel) {
  const TrackingRun run = runNtsm(4.0, 1e-5, [](double) { return Vec3::Zero(); });
  EXPECT_LT(run.sliding_settle_time_s, 1.5);
  EXPECT_LT(run.max_sliding_after_settle, 1e-5);  // and it stays there
  EXPECT_LT(run.max_error_in_last_second_m, 2e-5);
}

TEST(Ntsm, KeepsTheErrorBoundedUnderADisturbanceSmallerThanKappa) {
  // |d| <= 0.6 kappa per axis. Inside the tanh boundary layer tanh(k_s s) balances d / kappa,
  // so |s| <= atanh(0.6) / k_s = 3.5 mm per axis; on the surface e decays towards s, so each
  // axis's error ends within the same bound.
  const auto disturbance = [](double t) {
    return Vec3(6.0 * std::sin(3 * t), 6.0 * std::cos(2 * t), -5.0);
  };
  const TrackingRun run = runNtsm(5.0, 4e-3, disturbance);
  EXPECT_LT(run.sliding_settle_time_s, 1.0);
  EXPECT_LT(run.max_sliding_after_settle, std::atanh(0.6) / 200.0 * 1.05);
  EXPECT_LT(run.max_error_in_last_second_m, std::atanh(0.6) / 200.0 * 1.05);
}

TEST(Ntsm, ValidatesItsParameters) {
  auto rejected = [](NtsmGains g, const std::string& needle) {
    test::expectInvalidArgument([&] { NtsmController<3> c(g); }, needle);
  };
  NtsmGains g = paperNtsm();
  EXPECT_NO_THROW(NtsmController<3>{g});
  g.alpha_numerator = 7;
  g.alpha_denominator = 5;
  EXPECT_NO_THROW(NtsmController<3>{g});
  for (auto [p, q] : {std::pair{3, 1}, {4, 3}, {9, 5}, {3, 5}, {-5, -3}, {5, 0}}) {
    g = paperNtsm();
    g.alpha_numerator = p;
    g.alpha_denominator = q;
    rejected(g, "alpha: " + std::to_string(p) + "/" + std::to_string(q));
  }
  g = paperNtsm();
  g.beta = 0.0;
  rejected(g, "beta");
  g = paperNtsm();
  g.kappa = -1.0;
  rejected(g, "kappa");
  g = paperNtsm();
  g.switching_sharpness = NAN;
  rejected(g, "k_s");
}

TEST(Impedance, RealizesTheTargetImpedanceOnTheNominalModel) {
  // M_d e'' + D_d e' + K_d e = h_e: a constant tip wrench settles at e = K_d^-1 h_e.
  const PhantomOmni arm(test::shippedArm().parameters);
  SingleArmPlant<3> plant(arm, nullptr);
  CartesianState desired;
  desired.position = Vec3(0.0, 0.05, 0.06);
  JV q0;
  ASSERT_TRUE(arm.inverseKinematics(desired.position, q0));
  plant.reset(q0, JV::Zero());
  AdmittanceGains gains;
  gains.inertia = Vec6::Constant(0.5);
  gains.stiffness = Vec6::Constant(60.0);
  gains.damping = Vec6::Constant(2.0 * std::sqrt(60.0));
  const ImpedanceController<3> impedance(gains);
  const Vec3 wrench(0.3, -0.2, 0.4);
  TaskSpaceDynamics<3> dyn;
  for (int k = 0; k < 8000; ++k) {
    ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, plant.q(), plant.qdot(), dyn), TaskSpaceStatus::kOk);
    CartesianState actual;
    actual.position = arm.tipPosition(plant.q());
    const Vec3 u = impedance.computeInput(dyn, actual, desired, wrench, Vec3::Zero());
    plant.step(dyn.jacobian.transpose() * u, dyn.jacobian.transpose() * wrench, 1e-3);
  }
  const Vec3 deflection = arm.tipPosition(plant.q()) - desired.position;
  EXPECT_LE((deflection - wrench / 60.0).norm(), 1e-7) << deflection.transpose();
}

}  // namespace
}  // namespace coop
