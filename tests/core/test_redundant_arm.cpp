// A second arm kind of another joint count (redundant_arm.hpp: four joints, a three-coordinate
// task) through the core: its model, the dynamically consistent task-space dynamics, and three of
// them carrying the object in the cooperative plant under the NTSM agents.

#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "agent_fixture.hpp"
#include "coop/core/control/agent_controller.hxx"
#include "coop/core/run/run_scenario.hpp"
#include "coop/core/sim/cooperative_plant.hxx"
#include "redundant_arm.hpp"
#include "redundant_arm_kind.hpp"

namespace coop {

// The one arm kind the library does not instantiate, instantiated here as an arm kind would be.
template class AgentController<4, 3>;
template class CooperativePlant<4>;

namespace {

using Arm = test::RedundantArm;
using JV = Arm::JointVector;

JV pose(double a, double b, double c, double d) {
  JV q;
  q << a, b, c, d;
  return q;
}

const JV kPoses[] = {pose(0.3, 0.4, -1.2, 0.2), pose(-1.0, 0.9, -0.8, -0.9),
                     pose(2.0, 0.1, -0.5, -0.6)};

TEST(RedundantArm, JacobianIsTheTipsDerivative) {
  const Arm arm;
  const double h = 1e-6;
  for (const JV& q : kPoses) {
    Arm::TaskJacobian numeric;
    for (int i = 0; i < 4; ++i) {
      const JV step = h * JV::Unit(i);
      numeric.col(i) = (arm.tipPosition(q + step) - arm.tipPosition(q - step)) / (2 * h);
    }
    EXPECT_LE((arm.jacobian(q) - numeric).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
  }
}

TEST(RedundantArm, GravityIsThePotentialsGradientAndMDotMinusTwoCIsSkew) {
  const Arm arm;
  const double h = 1e-6;
  const JV qdot = pose(0.5, -1.0, 2.0, 0.7);
  for (const JV& q : kPoses) {
    JV gradient;
    for (int i = 0; i < 4; ++i) {
      const JV step = h * JV::Unit(i);
      gradient(i) = (arm.potentialEnergy(q + step) - arm.potentialEnergy(q - step)) / (2 * h);
    }
    EXPECT_LE((arm.gravity(q) - gradient).cwiseAbs().maxCoeff(), 1e-8);
    const Arm::JointMatrix m_dot =
        (arm.inertia(q + h * qdot) - arm.inertia(q - h * qdot)) / (2 * h);
    const Arm::JointMatrix n = m_dot - 2 * arm.coriolis(q, qdot);
    EXPECT_LE((n + n.transpose()).cwiseAbs().maxCoeff(), 1e-7) << q.transpose();
    EXPECT_GT(arm.inertia(q).ldlt().vectorD().minCoeff(), 0.0);
  }
}

TEST(RedundantArm, InverseKinematicsReachesThePointWithTheTipLinkAtItsPitch) {
  const Arm arm;
  JV q = JV::Zero();
  const Vec3 target(0.10, -0.11, 0.05);
  ASSERT_TRUE(arm.inverseKinematics(target, q));
  EXPECT_LE((arm.tipPosition(q) - target).norm(), 1e-12);
  EXPECT_NEAR(q(1) + q(2) + q(3), test::RedundantArmParameters{}.tip_pitch_rad, 1e-12);
  EXPECT_FALSE(arm.inverseKinematics(Vec3(0.5, 0.0, 0.0), q)) << "beyond the arm's reach";
}

// u = Mbar a + Cbar xdot + Gbar, mapped by J^T, gives the task acceleration a; the null-space
// torque moves no task coordinate.
TEST(RedundantArm, TaskSpaceDynamicsGiveTheCommandedTaskAcceleration) {
  const Arm arm;
  const JV qdot = pose(0.4, -0.6, 0.9, -0.3);
  const Vec3 a(0.3, -0.2, 0.5);
  for (const JV& q : kPoses) {
    TaskSpaceDynamics<3, 4> dyn;
    ASSERT_EQ(computeTaskSpaceDynamics(arm, q, qdot, dyn), TaskSpaceStatus::kOk);
    const Vec3 u = dyn.inertia * a + dyn.coriolis_force + dyn.gravity;
    const auto qddot_of = [&](const JV& tau) {
      return JV(arm.inertia(q).ldlt().solve(tau - arm.coriolis(q, qdot) * qdot - arm.gravity(q)));
    };
    const JV qddot = qddot_of(dyn.jacobian.transpose() * u);
    const Vec3 xddot = arm.jacobian(q) * qddot + arm.jacobianDot(q, qdot) * qdot;
    EXPECT_LE((xddot - a).cwiseAbs().maxCoeff(), 1e-6) << q.transpose();
    const JV with_null_space = qddot_of(dyn.jacobian.transpose() * u + dyn.null_space_torque);
    EXPECT_LE((arm.jacobian(q) * (with_null_space - qddot)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// At rest, a zero task acceleration holds the whole arm still: J^T Gbar and the null space's
// N^T G make up the gravity torque between them.
TEST(RedundantArm, AtRestTheTaskAndItsNullSpaceHoldTheWholeGravity) {
  const Arm arm;
  for (const JV& q : kPoses) {
    TaskSpaceDynamics<3, 4> dyn;
    ASSERT_EQ(computeTaskSpaceDynamics(arm, q, JV(JV::Zero()), dyn), TaskSpaceStatus::kOk);
    const JV tau = dyn.jacobian.transpose() * dyn.gravity + dyn.null_space_torque;
    EXPECT_LE((tau - arm.gravity(q)).cwiseAbs().maxCoeff(), 1e-12) << q.transpose();
  }
}

// Three redundant arms around the paper's object, each base where its grasp points, the object
// following the paper's 1 cm circle.
struct RedundantTeam {
  Arm plant_arm{test::RedundantArmParameters{}, 0.9};  // the model error of the paper's plant
  Arm nominal_arm;
  CommunicationGraph graph = test::centralizedGraph();
  std::vector<AgentControllerConfig> configs;
  CooperativePlantConfig<4> plant_config;

  RedundantTeam() {
    for (std::size_t i = 0; i < 3; ++i) {
      AgentControllerConfig c = test::paperAgentConfig(i, ControlLaw::kAdmittanceNtsm);
      const Vec3 outwards = c.grasps[i].offset_object_m.normalized();
      c.base_frame = FrameTransform(Quat::Identity(), 0.2 * outwards);
      plant_config.agents.push_back({c.base_frame, c.grasps[i]});
      plant_config.object = c.object;
      configs.push_back(c);
    }
    plant_config.friction_enabled = false;
    plant_config.torque_limits.max_abs_n_m = JV::Constant(1e9);
    plant_config.substeps = 2;
  }
};

TEST(RedundantArm, ThreeOfThemCarryTheObjectAlongItsTrajectory) {
  RedundantTeam team;
  CooperativePlant<4> plant(team.plant_arm, team.plant_config);
  ASSERT_EQ(plant.initialize(test::paperObjectAt(0.0)), -1);
  std::vector<AgentController<4, 3>> agents;
  for (std::size_t i = 0; i < 3; ++i) {
    agents.emplace_back(team.nominal_arm, team.graph, team.configs[i]);
    agents.back().reset(graspPointState(test::paperObjectAt(0.0), team.configs[i].grasps[i]));
  }
  const double dt = 1e-3;
  std::vector<JointValues> torques(3, JointValues::Zero(4));
  double worst_late_error_m = 0.0;
  double worst_joint_rate = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * dt;
    for (std::size_t i = 0; i < 3; ++i) {
      const AgentMeasurement& m = plant.measurement(i);
      ASSERT_EQ(m.q_rad.size(), 4);
      agents[i].setDesiredObject(test::paperObjectAt(t));
      const auto& out = agents[i].step(m.q_rad, m.qdot_rad_s, dt);
      ASSERT_EQ(out.status, AgentStepStatus::kOk) << "agent " << i << " at step " << k;
      torques[i] = out.joint_torque;
      if (t >= 1.0) {
        worst_joint_rate = std::max(worst_joint_rate, m.qdot_rad_s.cwiseAbs().maxCoeff());
      }
    }
    plant.step(torques, Wrench::Zero(), dt);
    if (t >= 1.0) {
      const Vec3 error = plant.object().position - test::paperObjectAt(t + dt).position;
      worst_late_error_m = std::max(worst_late_error_m, error.norm());
    }
  }
  // The 10 % model error leaves the NTSM's boundary layer a steady 0.44 mm (s = d / (kappa k_s)
  // for a disturbance d of about 1 m/s^2); joints turn at about 0.1 rad/s to follow the circle.
  // Without the null space's share of gravity the self-motion sags and speeds up past 1.5 rad/s.
  EXPECT_LT(worst_late_error_m, 1e-3);
  EXPECT_LT(plant.constraintViolation(), 1e-9);
  EXPECT_LT(worst_joint_rate, 0.3) << "the self-motion stays held and damped";
  RecordProperty("worst_object_error_after_1s_m", std::to_string(worst_late_error_m));
}

Scenario redundantScenario(const std::string& kind = "redundant_test") {
  return test::centralizedOnArmKind(kind, std::string(COOP_TEST_TMP_DIR), {"timing.duration_s=3"});
}

TEST(RedundantArm, AScenarioThatNamesTheKindRunsItsArmsThroughTheWholeRun) {
  test::registerRedundantArmKind();
  const Scenario s = redundantScenario();
  EXPECT_EQ(s.jointCount(), 4);
  const std::string folder = std::string(COOP_TEST_TMP_DIR) + "/redundant_run";
  const nlohmann::json summary = runScenario(s, folder);
  // The shipped Omni case gives 3.3 mm over 35 s with its force pulses; these 3 s have none.
  EXPECT_LT(summary["object"]["object_rms_vs_desired_m"].get<double>(), 1e-3);
  EXPECT_EQ(summary["arm_kind"], "redundant_test");
  EXPECT_EQ(summary["joint_count"], 4);
  std::ifstream csv(folder + "/timeseries.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("a1_tau_cmd_4"), std::string::npos) << "one column per joint: " << header;
  EXPECT_EQ(header.find("a1_tau_cmd_5"), std::string::npos);
}

TEST(RedundantArm, AScenarioRefusesAnUnknownKindInTheWordsOfEveryValue) {
  test::registerRedundantArmKind();
  try {
    redundantScenario("scara");
    FAIL() << "an unknown arm kind was taken";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "arm_kind: must be one of: phantom_omni, redundant_test, found 'scara'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace coop
