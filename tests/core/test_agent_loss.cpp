// An agent lost mid-carry (docs/faults_model.md): the survivors' grasp matrix and its
// pseudo-inverse, the rule for the links of the communication graph, the controller that
// applies both, the plant that releases an arm, and short in-process runs with a fault.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "agent_fixture.hpp"
#include "agent_loss_metrics.hpp"
#include "coop/core/control/agent_loss.hpp"
#include "coop/core/control/load_distribution.hpp"
#include "coop/core/run/closed_loop.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

Scenario shipped(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return loadScenario(test::sourcePath("scenarios/" + name + ".yaml"), overrides);
}

CarrierMask allBut(std::size_t n, std::size_t lost) {
  CarrierMask m(n, 1);
  m[lost] = 0;
  return m;
}

std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3e", value);
  return text;
}

// The weight the grasps must hold up: h_o = [-m g; 0].
Wrench weightOf(const ObjectParameters& object) {
  return objectGravityWrench(object);
}

// sum_k G_k share_k for point contacts: what the shares do to the object.
Wrench appliedByPointShares(const Quat& orientation, const std::vector<GraspGeometry>& grasps,
                            const std::vector<Wrench>& shares) {
  Wrench h = Wrench::Zero();
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    const Vec3 f = shares[k].head<3>();
    h.head<3>() += f;
    h.tail<3>() += (orientation * grasps[k].offset_object_m).cross(f);
  }
  return h;
}

TEST(ReducedGrasp, ThreePointContactsMinusAnyOneLoseTheRotationAboutTheLineThroughTheOthers) {
  const std::vector<GraspGeometry> grasps = test::paperGrasps();
  const Quat identity = Quat::Identity();
  const GraspConditioning full = graspConditioning(
      carrierGraspMatrix(identity, grasps, CarrierMask(3, 1), GraspContact::kPoint));
  EXPECT_EQ(full.rank, 6);
  EXPECT_GT(full.smallest_singular_value, 1e-2);
  RecordProperty("singular_values_of_all_three", scientific(full.largest_singular_value) + " .. " +
                                                     scientific(full.smallest_singular_value));
  for (std::size_t lost = 0; lost < 3; ++lost) {
    const GraspConditioning c = graspConditioning(
        carrierGraspMatrix(identity, grasps, allBut(3, lost), GraspContact::kPoint));
    EXPECT_EQ(c.rank, 5) << "agent " << lost + 1 << " lost";
    EXPECT_LT(c.smallest_singular_value, 1e-12 * c.largest_singular_value);
    // The wrench no survivor can apply is a moment about the line through the other two.
    const std::size_t a = (lost + 1) % 3, b = (lost + 2) % 3;
    const Vec3 line = (grasps[b].offset_object_m - grasps[a].offset_object_m).normalized();
    const Vec3 moment = c.weakest_direction.tail<3>();
    EXPECT_GT(moment.norm(), 0.5);
    EXPECT_LT(moment.normalized().cross(line).norm(), 1e-9) << moment.transpose();
    RecordProperty(
        "singular_values_without_agent_" + std::to_string(lost + 1),
        scientific(c.largest_singular_value) + " .. " + scientific(c.smallest_singular_value));
  }
}

TEST(ReducedGrasp, TheFourArmGraspsKeepFullRankWithoutAnyOneArm) {
  const Scenario s = shipped("four_arms");
  const std::vector<GraspGeometry> grasps = graspsOf(s);
  ASSERT_EQ(grasps.size(), 4u);
  const GraspConditioning full = graspConditioning(carrierGraspMatrix(
      s.trajectory.orientation, grasps, CarrierMask(4, 1), GraspContact::kPoint));
  RecordProperty("singular_values_of_all_four", scientific(full.largest_singular_value) + " .. " +
                                                    scientific(full.smallest_singular_value));
  for (std::size_t lost = 0; lost < 4; ++lost) {
    const GraspConditioning c = graspConditioning(carrierGraspMatrix(
        s.trajectory.orientation, grasps, allBut(4, lost), GraspContact::kPoint));
    EXPECT_EQ(c.rank, 6) << "agent " << lost + 1 << " lost";
    EXPECT_GT(c.smallest_singular_value, 1e-2) << "agent " << lost + 1 << " lost";
    RecordProperty(
        "singular_values_without_agent_" + std::to_string(lost + 1),
        scientific(c.largest_singular_value) + " .. " + scientific(c.smallest_singular_value));
  }
}

TEST(ReducedGrasp, ThePseudoInverseOverTheSurvivorsReproducesTheObjectWrenchWithTheLostShareZero) {
  const Scenario s = shipped("four_arms");
  const std::vector<GraspGeometry> grasps = graspsOf(s);
  const Quat tilted = quaternionFromZyx(0.35, 0.35, 0.35);
  Wrench h;
  h << 0.1, -0.2, 0.98, 0.003, -0.002, 0.001;
  for (std::size_t lost = 0; lost < 4; ++lost) {
    const CarrierMask carrying = allBut(4, lost);
    std::vector<Wrench> shares;
    for (std::size_t k = 0; k < 4; ++k) {
      shares.push_back(carrierShare(tilted, grasps, carrying, GraspContact::kPoint, h, k));
      EXPECT_EQ(shares.back().tail<3>(), Vec3::Zero()) << "a point contact passes no moment";
    }
    EXPECT_EQ(shares[lost], Wrench::Zero()) << "agent " << lost + 1;
    EXPECT_LT((appliedByPointShares(tilted, grasps, shares) - h).norm(), 1e-12)
        << "agent " << lost + 1 << " lost";
    // The same as the Moore-Penrose inverse of the 6 x 12 matrix with the lost columns zero.
    const Eigen::MatrixXd g = carrierGraspMatrix(tilted, grasps, carrying, GraspContact::kPoint);
    const Eigen::VectorXd reference = g.completeOrthogonalDecomposition().pseudoInverse() * h;
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_LT(
          (reference.segment<3>(static_cast<Eigen::Index>(3 * k)) - shares[k].head<3>()).norm(),
          1e-12);
    }
  }
}

TEST(ReducedGrasp, WithEveryAgentCarryingTheSplitIsTheClosedFormOfEveryRunWithoutFault) {
  const std::vector<GraspGeometry> grasps = test::paperGrasps();
  const CarrierMask all(3, 1);
  const Quat tilted = quaternionFromZyx(0.35, 0.35, 0.35);
  const Wrench weight = weightOf(test::paperAgentConfig(0, ControlLaw::kAdmittanceNtsm).object);
  Wrench h;
  h << 0.1, -0.2, 0.98, 0.003, -0.002, 0.001;
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LT((carrierShare(tilted, grasps, all, GraspContact::kPoint, weight, k).head<3>() -
               distributeForce(3, weight.head<3>()))
                  .norm(),
              1e-12);
    EXPECT_LT((carrierShare(tilted, grasps, all, GraspContact::kRigid, h, k) -
               distributeWrench(tilted, grasps, h, k))
                  .norm(),
              1e-12);
  }
}

TEST(ReducedGrasp, TwoOfThreeArmsHoldTheWeightButNotItsMomentAboutTheLineThroughThem) {
  const std::vector<GraspGeometry> grasps = test::paperGrasps();
  const ObjectParameters object = test::paperAgentConfig(0, ControlLaw::kAdmittanceNtsm).object;
  const Wrench weight = weightOf(object);
  const std::size_t lost = 1;  // agent 2
  std::vector<Wrench> shares;
  for (std::size_t k = 0; k < 3; ++k) {
    shares.push_back(
        carrierShare(Quat::Identity(), grasps, allBut(3, lost), GraspContact::kPoint, weight, k));
  }
  const Wrench applied = appliedByPointShares(Quat::Identity(), grasps, shares);
  EXPECT_GT(applied.z() / weight.z(), 0.99);
  // The missing moment, about the line through agents 1 and 3, is the weight times the distance
  // of the centre of mass from that line: r / 2 = 25 mm for the paper's grasps.
  const Vec3 a = grasps[0].offset_object_m, b = grasps[2].offset_object_m;
  const Vec3 line = (b - a).normalized();
  const double distance = (a - a.dot(line) * line).norm();
  EXPECT_NEAR(distance, 0.025, 1e-12);
  const double missing = std::abs(line.dot(applied.tail<3>() - weight.tail<3>()));
  EXPECT_NEAR(missing, weight.z() * distance, 0.01 * weight.z() * distance);
  RecordProperty("missing_moment_n_m", scientific(missing));
}

TEST(AgentLossRule, ALostNeighbourIsDroppedWhileAnotherInputLives) {
  InputLink leader = nominalLink(1.0);
  std::vector<InputLink> neighbours = {nominalLink(1.0), nominalLink(2.0)};
  neighbours[0].lost = true;
  applyAgentLossRule({}, leader, neighbours);
  EXPECT_EQ(leader.weight, 1.0);
  EXPECT_EQ(neighbours[0].weight, 0.0);
  EXPECT_EQ(neighbours[1].weight, 2.0);
  EXPECT_FALSE(neighbours[0].last_estimate);

  InputLink no_leader = nominalLink(0.0);
  applyAgentLossRule({}, no_leader, neighbours);
  EXPECT_EQ(no_leader.weight, 0.0) << "agent 2 is still heard";
  EXPECT_EQ(neighbours[1].weight, 2.0);
}

TEST(AgentLossRule, AnOrphanHearsTheLeaderWithTheWeightOfTheLinksItLost) {
  InputLink leader = nominalLink(0.0);
  std::vector<InputLink> neighbours = {nominalLink(0.5), nominalLink(1.5)};
  neighbours[0].lost = true;
  neighbours[1].lost = true;
  applyAgentLossRule({}, leader, neighbours);
  EXPECT_EQ(leader.weight, 2.0);
  EXPECT_EQ(neighbours[0].weight, 0.0);
  EXPECT_EQ(neighbours[1].weight, 0.0);
}

TEST(AgentLossRule, AnOrphanThatCannotHearTheLeaderKeepsTheLastEstimates) {
  InputLink leader = nominalLink(0.0);
  std::vector<InputLink> neighbours = {nominalLink(1.0)};
  neighbours[0].lost = true;
  AgentLossRule rule;
  rule.orphan_hears_leader = false;
  applyAgentLossRule(rule, leader, neighbours);
  EXPECT_EQ(leader.weight, 0.0);
  EXPECT_EQ(neighbours[0].weight, 1.0);
  EXPECT_TRUE(neighbours[0].last_estimate);
}

// One agent of the paper's set-up, at its nominal grasp with the object at rest.
struct HeldAgent {
  HeldAgent(const CommunicationGraph& graph, std::size_t agent)
      : arm(test::shippedArm().parameters),
        grasps(test::paperGrasps()),
        controller(arm, graph, test::paperAgentConfig(agent, ControlLaw::kAdmittanceNtsm)) {
    object.position = Vec3(0.0, 0.0, 0.06);
    controller.reset(graspPointState(object, grasps[agent]));
    EXPECT_TRUE(arm.inverseKinematics(Vec3(0.0, 0.05, 0.06), q));
  }
  const AgentStepOutput<3>& step() {
    return controller.step(q, PhantomOmni::JointVector::Zero(), 1e-3);
  }

  PhantomOmni arm;
  std::vector<GraspGeometry> grasps;
  AgentController<3> controller;
  CartesianState object;
  PhantomOmni::JointVector q;
};

TEST(AgentLossController, TheSurvivorsFeedForwardSplitsTheWeightOverThemselves) {
  const CommunicationGraph graph = test::centralizedGraph();
  const ObjectParameters object = test::paperAgentConfig(0, ControlLaw::kAdmittanceNtsm).object;
  const double weight = weightOf(object).z();
  double sum_z = 0.0;
  for (std::size_t agent : {0u, 2u}) {
    HeldAgent a(graph, agent);
    a.controller.setDesiredObject(a.object);
    a.step();
    EXPECT_NEAR(a.controller.loadShareWorld().z(), weight / 3.0, 1e-12);
    ASSERT_TRUE(a.controller.markAgentLost(1, {}));
    a.step();
    const Vec3 expected = carrierShare(Quat::Identity(), a.grasps, allBut(3, 1),
                                       GraspContact::kPoint, weightOf(object), agent)
                              .head<3>();
    EXPECT_LT((a.controller.loadShareWorld() - expected).norm(), 1e-12);
    EXPECT_EQ(a.controller.carriers(), allBut(3, 1));
    sum_z += a.controller.loadShareWorld().z();
  }
  EXPECT_GT(sum_z / weight, 0.99);
  EXPECT_LT(sum_z / weight, 1.0 + 1e-12);
}

TEST(AgentLossController, AnOrphanOfTheChainTurnsToTheLeaderAndIgnoresTheLostAgent) {
  HeldAgent a(test::chainGraph(), 2);  // agent 3 hears agent 2 only
  EXPECT_FALSE(a.controller.listensToLeader());
  EXPECT_FALSE(a.controller.markAgentLost(2, {})) << "itself";
  EXPECT_FALSE(a.controller.markAgentLost(7, {})) << "not an agent";
  EXPECT_TRUE(a.controller.markAgentLost(1, {}));
  EXPECT_TRUE(a.controller.listensToLeader());
  EXPECT_FALSE(a.controller.setNeighbourReference(1, graspPointState(a.object, a.grasps[1])));
  // From here on it tracks the leader's desired grasp point: shift the object and the reference
  // follows.
  CartesianState moved = a.object;
  moved.position += Vec3(0.005, 0.0, 0.0);
  for (int k = 0; k < 3000; ++k) {
    a.controller.setDesiredObject(moved);
    a.step();
  }
  EXPECT_LT((a.controller.referenceWorld().position - graspPointState(moved, a.grasps[2]).position)
                .norm(),
            1e-5);
}

TEST(AgentLossController, AnAgentHeardAgainCarriesItsShareAndItsLinkIsBack) {
  HeldAgent a(test::chainGraph(), 2);  // agent 3 hears agent 2 only
  a.controller.setDesiredObject(a.object);
  EXPECT_FALSE(a.controller.markAgentBack(1, {})) << "not lost";
  ASSERT_TRUE(a.controller.markAgentLost(1, {}));
  ASSERT_TRUE(a.controller.listensToLeader());
  EXPECT_TRUE(a.controller.markAgentBack(1, {}));
  EXPECT_FALSE(a.controller.listensToLeader()) << "the orphan's fallback is over";
  EXPECT_EQ(a.controller.carriers(), CarrierMask(3, 1)) << "every agent carries again";
  EXPECT_TRUE(a.controller.setNeighbourReference(1, graspPointState(a.object, a.grasps[1])));
  EXPECT_TRUE(a.controller.setNeighbourMeasured(1, graspPointState(a.object, a.grasps[1])));
  a.step();
  EXPECT_NEAR(a.controller.loadShareWorld().z(),
              weightOf(test::paperAgentConfig(0, ControlLaw::kAdmittanceNtsm).object).z() / 3.0,
              1e-12);
}

TEST(AgentLossController, WithoutTheLeaderAnOrphanSettlesOnTheLastEstimateHeldStill) {
  HeldAgent a(test::chainGraph(), 2);
  CartesianState last = graspPointState(a.object, a.grasps[1]);
  last.position += Vec3(0.0, 0.004, 0.0);
  last.linear_velocity = Vec3(0.0, 0.01, 0.0);  // moving when the link was lost
  a.controller.setNeighbourReference(1, last);
  a.controller.setNeighbourMeasured(1, last);
  AgentLossRule rule;
  rule.orphan_hears_leader = false;
  ASSERT_TRUE(a.controller.markAgentLost(1, rule));
  EXPECT_FALSE(a.controller.listensToLeader());
  for (int k = 0; k < 3000; ++k) {
    a.step();
  }
  // Agent 3's estimate of its own reference from agent 2's last one (II.G), at rest.
  const Vec3 target = last.position + (a.grasps[2].offset_object_m - a.grasps[1].offset_object_m);
  EXPECT_LT((a.controller.referenceWorld().position - target).norm(), 1e-5);
  EXPECT_LT(a.controller.referenceWorld().linear_velocity.norm(), 1e-4);
}

TEST(AgentFaultConfig, EveryBadFaultIsNamedWithItsField) {
  const Scenario s = shipped("centralized");
  const auto expectError = [&](const RunFaults& f, const std::string& needle) {
    try {
      validateFaults(f, s);
      ADD_FAILURE() << "accepted, expected '" << needle << "'";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  using V = AgentFault::Variant;
  expectError(test::agentLost(3, 1.0, V::kHold, 0.0),
              "faults.lost_agents[0].agent: 4 is not an agent of the scenario (1 .. 3)");
  expectError(test::agentLost(1, -1.0, V::kHold, 0.0), "faults.lost_agents[0].time_s: -1");
  expectError(test::agentLost(1, 35.0, V::kHold, 0.0), "faults.lost_agents[0].time_s: 35");
  expectError(test::agentLost(1, 1.0, V::kHold, std::nan("")),
              "faults.lost_agents[0].detection_delay_s: nan");
  RunFaults twice = test::agentLost(1, 1.0, V::kHold, 0.0);
  twice.lost_agents.push_back({1, 2.0, V::kRelease, 0.0});
  expectError(twice, "faults.lost_agents[1].agent: 2 is already lost");
  RunFaults all = twice;
  all.lost_agents[1].agent = 0;
  all.lost_agents.push_back({2, 3.0, V::kHold, 0.0});
  expectError(all, "every agent would be lost");
  EXPECT_NO_THROW(validateFaults(test::agentLost(1, 1.0, V::kRelease, 0.005), s));
}

TEST(AgentFaultRun, AFaultedRunIsBitIdenticalToTheFaultFreeOneUntilTheLoss) {
  const Scenario s = shipped("decentralized", {"timing.duration_s=0.8"});
  ClosedLoop clean(s, RunFaults{});
  ClosedLoop faulted(s, test::agentLost(1, 0.5, AgentFault::Variant::kHold, 0.005));
  bool differs_after = false;
  while (!clean.done()) {
    clean.step();
    faulted.step();
    const bool same = clean.objectActual().position == faulted.objectActual().position &&
                      clean.agent(2).torque_commanded == faulted.agent(2).torque_commanded;
    if (clean.record().time_s < 0.5) {
      ASSERT_TRUE(same) << "t = " << clean.record().time_s;
    } else {
      differs_after = differs_after || !same;
    }
  }
  EXPECT_TRUE(differs_after);
}

TEST(AgentFaultRun, TheLostArmGetsItsHeldCommandThenTheSafeTorque) {
  const Scenario s = shipped("centralized", {"timing.duration_s=0.6"});
  ClosedLoop loop(s, test::agentLost(1, 0.5, AgentFault::Variant::kHold, 0.005));
  const PhantomOmni nominal(s.arm.parameters);
  Vec3 last_command = Vec3::Zero();
  std::size_t lost_steps = 0;
  while (!loop.done()) {
    const Vec3 q_before = loop.plant().measurement(1).q_rad;
    loop.step();
    const AgentRecord& r = loop.agent(1);
    if (!loop.agentLost(1)) {
      last_command = r.torque_commanded;
      continue;
    }
    ++lost_steps;
    // stale_periods = 3: the command of the last step before the loss covers three more.
    const Vec3 expected = lost_steps <= 3 ? last_command : nominal.gravity(q_before);
    EXPECT_EQ(r.status, AgentStepStatus::kStale);
    EXPECT_EQ(r.torque_applied, expected) << "lost step " << lost_steps;
  }
  EXPECT_EQ(lost_steps, 100u);
}

TEST(AgentFaultRun, FourArmsHoldTheObjectWithinFiveMillimetresWhenAnyOneIsLost) {
  // A short run: the loss at 1 s in the initial hold, then the first leg of the trajectory.
  const Scenario s = shipped("four_arms", {"timing.duration_s=3"});
  for (std::size_t lost = 0; lost < 4; ++lost) {
    for (const AgentFault::Variant v :
         {AgentFault::Variant::kHold, AgentFault::Variant::kRelease}) {
      const test::LossMetrics m = test::measureLoss(s, test::agentLost(lost, 1.0, v, 0.005));
      const std::string run = "agent " + std::to_string(lost + 1) + " lost, " + variantName(v);
      EXPECT_TRUE(m.finite) << run;
      EXPECT_LT(m.drop_m, 5e-3) << run << ": " << test::describe(m);
      EXPECT_LT(m.peak_turn_deg, 5.0) << run << ": " << test::describe(m);
      std::printf("[ measured ] %s: %s\n", run.c_str(), test::describe(m).c_str());
    }
  }
}

TEST(AgentFaultRun, ThreeArmsThatReleaseOneLetTheObjectTurnAboutTheLineThroughTheOthers) {
  const Scenario s = shipped("centralized", {"timing.duration_s=2"});
  ClosedLoop loop(s, test::agentLost(1, 1.0, AgentFault::Variant::kRelease, 0.005));
  while (!loop.done()) {
    loop.step();
  }
  EXPECT_FALSE(loop.plant().holdsGrasp(1));
  EXPECT_EQ(loop.plant().graspForce(1), Vec3::Zero());
  EXPECT_LT(loop.plant().constraintViolation(), 1e-9) << "the others keep their grasps";
  // The rotation is about the line through the grasps of agents 1 and 3.
  const std::vector<GraspGeometry> grasps = graspsOf(s);
  const Vec3 line = (grasps[2].offset_object_m - grasps[0].offset_object_m).normalized();
  const Eigen::AngleAxisd turn(loop.objectActual().orientation *
                               s.trajectory.orientation.conjugate());
  EXPECT_GT(turn.angle(), 10.0 * M_PI / 180.0);
  EXPECT_GT(std::abs(turn.axis().dot(line)), 0.99) << turn.axis().transpose();
  RecordProperty("turn_deg", scientific(turn.angle() * 180.0 / M_PI));
}

}  // namespace
}  // namespace coop
