// Physics of the closed-chain plant: energy, constraints, internal force, step-size accuracy.

#include <gtest/gtest.h>

#include <sstream>

#include "agent_fixture.hpp"
#include "coop/core/model/task_space.hpp"
#include "coop/core/sim/cooperative_plant.hpp"

namespace coop {
namespace {

CooperativePlantConfig<3> paperPlantConfig(bool friction, int substeps) {
  CooperativePlantConfig<3> c;
  for (std::size_t i = 0; i < 3; ++i) {
    const AgentControllerConfig agent = test::paperAgentConfig(i, ControlLaw::kAdmittanceNtsm);
    c.agents.push_back({agent.base_frame, agent.grasps[i]});
    c.object = agent.object;
  }
  c.friction_enabled = friction;
  c.friction = test::shippedArm().friction;
  c.friction.coulomb_smoothing_rad_s = 0.01;
  c.torque_limits.max_abs_n_m = Vec3::Constant(1e9);  // unlimited unless a test sets them
  c.substeps = substeps;
  return c;
}

CartesianState objectAt(const Vec3& p, const Quat& xi = Quat::Identity()) {
  CartesianState o;
  o.position = p;
  o.orientation = xi;
  return o;
}

TEST(CooperativePlant, PassiveChainConservesEnergyAndKeepsItsGrasps) {
  // No torque, no friction, no damping: the chain moves under gravity alone.
  const PhantomOmni arm(test::shippedArm().parameters);
  CooperativePlant<3> plant(arm, paperPlantConfig(false, 4));
  ASSERT_EQ(plant.initialize(objectAt(Vec3(0.0, 0.0, 0.06))), -1);
  const double e0 = plant.totalEnergy();
  const std::vector<JointValues> zero(3, JointValues::Zero(3));
  double worst_constraint = plant.constraintViolation();
  double worst_drift = 0.0;
  double travelled = 0.0;
  const Vec3 start = plant.object().position;
  for (int k = 0; k < 2000; ++k) {
    plant.step(zero, Wrench::Zero(), 1e-3);
    worst_constraint = std::max(worst_constraint, plant.constraintViolation());
    worst_drift = std::max(worst_drift, std::abs(plant.totalEnergy() - e0) / std::abs(e0));
    travelled = std::max(travelled, (plant.object().position - start).norm());
  }
  EXPECT_GT(travelled, 0.005);  // it really moved, so the energy check means something
  EXPECT_LT(worst_drift, 1e-6);
  EXPECT_LT(worst_constraint, 1e-9);
  std::ostringstream record;
  record << std::scientific << worst_drift << " over " << travelled << " m of travel";
  RecordProperty("relative_energy_drift", record.str());
}

TEST(CooperativePlant, PureLoadDistributionOnTheNominalModelHoldsWithoutInternalForce) {
  // Each arm compensates its own gravity and carries its share m_o g / N of the object:
  // tau_i = J_i^T (Gbar_i + R_i F_o / N). The object hangs still and the grasps do not squeeze it.
  const PhantomOmni arm(test::shippedArm().parameters);
  const CooperativePlantConfig<3> config = paperPlantConfig(false, 2);
  CooperativePlant<3> plant(arm, config);
  ASSERT_EQ(plant.initialize(objectAt(Vec3(0.01, -0.005, 0.06))), -1);
  const Vec3 share_world = -config.object.mass_kg * config.object.gravity_m_s2 / 3.0;
  std::vector<JointValues> torque(3);
  TaskSpaceDynamics<3> dyn;
  double worst_internal = 0.0;
  for (int k = 0; k < 1000; ++k) {
    for (std::size_t i = 0; i < 3; ++i) {
      const AgentMeasurement& m = plant.measurement(i);
      ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, m.q_rad, m.qdot_rad_s, dyn), TaskSpaceStatus::kOk);
      const Vec3 share = config.agents[i].base_frame.vectorToFrame(share_world);
      torque[i] = dyn.jacobian.transpose() * (dyn.gravity + share);
    }
    plant.step(torque, Wrench::Zero(), 1e-3);
    for (std::size_t i = 0; i < 3; ++i) {
      worst_internal = std::max(worst_internal, plant.internalForce(i).norm());
    }
  }
  EXPECT_LT((plant.object().position - Vec3(0.01, -0.005, 0.06)).norm(), 1e-9);
  EXPECT_LT(worst_internal, 1e-9);
  // The grasp forces are the shares themselves.
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT((plant.graspForce(i) - share_world).norm(), 1e-9);
  }
}

TEST(CooperativePlant, SqueezingTheObjectShowsAsInternalForce) {
  // The same hold plus opposing pushes along the grasp offsets: the object still does not move,
  // and exactly that squeeze appears as internal force.
  const PhantomOmni arm(test::shippedArm().parameters);
  const CooperativePlantConfig<3> config = paperPlantConfig(false, 2);
  CooperativePlant<3> plant(arm, config);
  ASSERT_EQ(plant.initialize(objectAt(Vec3(0.0, 0.0, 0.06))), -1);
  const Vec3 share_world = -config.object.mass_kg * config.object.gravity_m_s2 / 3.0;
  std::vector<JointValues> torque(3);
  TaskSpaceDynamics<3> dyn;
  for (int k = 0; k < 200; ++k) {
    for (std::size_t i = 0; i < 3; ++i) {
      const AgentMeasurement& m = plant.measurement(i);
      ASSERT_EQ(computeTaskSpaceDynamics<3>(arm, m.q_rad, m.qdot_rad_s, dyn), TaskSpaceStatus::kOk);
      const Vec3 squeeze = -0.2 * config.agents[i].grasp.offset_object_m.normalized();  // inwards
      const Vec3 f = config.agents[i].base_frame.vectorToFrame(share_world + squeeze);
      torque[i] = dyn.jacobian.transpose() * (dyn.gravity + f);
    }
    plant.step(torque, Wrench::Zero(), 1e-3);
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const Vec3 squeeze = -0.2 * config.agents[i].grasp.offset_object_m.normalized();
    EXPECT_LT((plant.internalForce(i) - squeeze).norm(), 1e-8)
        << plant.internalForce(i).transpose();
  }
  EXPECT_LT((plant.object().position - Vec3(0.0, 0.0, 0.06)).norm(), 1e-9);
}

TEST(CooperativePlant, ReportsAnUnreachableGrasp) {
  const PhantomOmni arm(test::shippedArm().parameters);
  CooperativePlant<3> plant(arm, paperPlantConfig(false, 1));
  EXPECT_EQ(plant.initialize(objectAt(Vec3(0.0, 0.0, 0.6))), 0);  // 60 cm up: nobody reaches
}

TEST(CooperativePlant, SaturatesCommandedTorques) {
  const PhantomOmni arm(test::shippedArm().parameters);
  CooperativePlantConfig<3> config = paperPlantConfig(false, 1);
  config.torque_limits = test::shippedArm().torque_limits;
  CooperativePlant<3> plant(arm, config);
  ASSERT_EQ(plant.initialize(objectAt(Vec3(0.0, 0.0, 0.06))), -1);
  plant.step({Vec3(1.0, -0.1, -5.0), Vec3::Zero(), Vec3::Zero()}, Wrench::Zero(), 1e-3);
  EXPECT_EQ(Vec3(plant.appliedTorque(0)), Vec3(0.30, -0.1, -0.20));
  EXPECT_EQ(plant.saturatedJoints(0), 2);
  EXPECT_EQ(plant.saturatedJoints(1), 0);
}

}  // namespace
}  // namespace coop
