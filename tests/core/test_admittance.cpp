// The admittance controller of Eqs. (5) and (6) and the communication graph.

#include <gtest/gtest.h>

#include <cmath>

#include "coop/core/control/admittance.hpp"
#include "coop/core/control/communication_graph.hpp"
#include "coop/core/control/decentralized_estimates.hpp"
#include "coop/core/sim/trajectory.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

// The paper's gains (section IV.A): M_d = 0.5 I, D_d = 2 sqrt(K_d) I, K_d = 60 I.
AdmittanceGains paperGains() {
  AdmittanceGains g;
  g.inertia = Vec6::Constant(0.5);
  g.stiffness = Vec6::Constant(60.0);
  g.damping = Vec6::Constant(2.0 * std::sqrt(60.0));
  return g;
}

TrajectorySpec paperTrajectory() {
  TrajectorySpec spec;
  spec.waypoints_m = {Vec3(0, 0, 0.06), Vec3(0.02, 0, 0.06), Vec3(-0.02, -0.02, 0.06),
                      Vec3(0, 0.02, 0.06)};
  spec.max_speed_m_s = 0.015;
  spec.max_acceleration_m_s2 = 0.015;
  spec.initial_hold_s = 1.0;
  spec.waypoint_hold_s = 1.0;
  spec.return_to_start = true;
  return spec;
}

TEST(Admittance, SettlesAtTheStaticDeflectionUnderAConstantWrench) {
  AdmittanceController admittance(paperGains());
  CartesianState desired;
  desired.position = Vec3(0.0, 0.05, 0.06);
  desired.orientation = quaternionFromZyx(0.3, 0.2, 0.1);
  admittance.reset(desired);
  AdmittanceInputs in;
  in.leader_weight = 1.0;
  in.desired = desired;
  in.external_wrench << 0.6, -0.3, 1.2, 0.01, -0.02, 0.005;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 kHz, many time constants of sqrt(M/K)
    admittance.step(in, 1e-3);
  }
  // e_a = K^-1 h (Eq. 5 at rest): translation p_r - p_d and the orientation error E.
  const Vec6 expected = in.external_wrench / 60.0;
  EXPECT_LE((admittance.error() - expected).cwiseAbs().maxCoeff(), 1e-9)
      << admittance.error().transpose();
  EXPECT_LE((admittance.reference().position - desired.position - expected.head<3>()).norm(), 1e-9);
  EXPECT_LE(admittance.reference().twist().norm(), 1e-9);
}

TEST(Admittance, FollowsTheDesiredTrajectoryWithoutAWrench) {
  const WaypointTrajectory trajectory(paperTrajectory());
  AdmittanceController admittance(paperGains());
  admittance.reset(trajectory.sample(0.0));
  AdmittanceInputs in;
  in.leader_weight = 1.0;
  double worst = 0.0;
  const double dt = 1e-3;
  for (int k = 0; k * dt <= trajectory.duration(); ++k) {
    in.desired = trajectory.sample(k * dt);
    const CartesianState& r = admittance.step(in, dt);  // X_r(t) beside x_d(t)
    worst = std::max(worst, (r.position - in.desired.position).norm());
  }
  // Eq. (6) feeds the desired acceleration forward, so only the time discretization separates
  // the reference from the trajectory.
  EXPECT_LT(worst, 2e-6);
}

TEST(Admittance, AChainedAgentFollowsItsNeighbourThroughTheEstimates) {
  // Agent 1 hears only agent 0 (II.G); agent 0 hears the leader and feels the wrench. In steady
  // state agent 1's reference is agent 0's deflected reference moved by the grasp offset.
  const auto grasps = test::paperGrasps();
  CartesianState object;
  object.position = Vec3(0, 0, 0.06);
  object.orientation = quaternionFromZyx(0.35, 0.35, 0.35);
  const CartesianState desired0 = graspPointState(object, grasps[0]);
  const CartesianState desired1 = graspPointState(object, grasps[1]);
  AdmittanceController agent0(paperGains()), agent1(paperGains());
  agent0.reset(desired0);
  agent1.reset(desired1);
  AdmittanceInputs in0;
  in0.leader_weight = 1.0;
  in0.desired = desired0;
  in0.external_wrench << 0.0, 0.9, 0.0, 0.0, 0.0, 0.0;
  NeighbourReference heard;
  heard.weight = 1.0;
  AdmittanceInputs in1;
  in1.neighbours = &heard;
  in1.neighbour_count = 1;
  in1.external_wrench = in0.external_wrench;  // ignored: b_1 = 0
  for (int k = 0; k < 15000; ++k) {
    heard.estimate = estimateReferenceFromNeighbour(agent0.reference(), grasps[0], grasps[1]);
    agent0.step(in0, 1e-3);
    agent1.step(in1, 1e-3);
  }
  const Vec3 deflection = in0.external_wrench.head<3>() / 60.0;
  EXPECT_LE((agent0.reference().position - desired0.position - deflection).norm(), 1e-8);
  EXPECT_LE((agent1.reference().position - desired1.position - deflection).norm(), 1e-8);
}

TEST(Admittance, HoldsStillWithNoInputAtAll) {
  AdmittanceController admittance(paperGains());
  CartesianState start;
  start.position = Vec3(0.01, 0.02, 0.03);
  start.linear_velocity = Vec3(0.1, 0.0, 0.0);
  admittance.reset(start);
  AdmittanceInputs none;
  none.external_wrench << 5, 5, 5, 0, 0, 0;  // no leader link: not felt
  for (int k = 0; k < 100; ++k) {
    admittance.step(none, 1e-3);
  }
  EXPECT_EQ(admittance.reference().position, start.position);
  EXPECT_EQ(admittance.reference().linear_velocity, Vec3::Zero());
}

TEST(Admittance, RejectsNonPositiveGains) {
  AdmittanceGains g = paperGains();
  g.damping(4) = 0.0;
  test::expectInvalidArgument([&] { AdmittanceController bad(g); }, "damping[4]");
}

TEST(CommunicationGraph, ChainIsValidAndNormalisesEquationSix) {
  const CommunicationGraph chain({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {1, 0, 0});
  EXPECT_FALSE(chain.isCentralized());
  EXPECT_EQ(chain.neighbours(2), std::vector<std::size_t>{1});
  EXPECT_TRUE(chain.neighbours(0).empty());
  EXPECT_EQ(chain.normaliser(0), 1.0);
  EXPECT_EQ(chain.normaliser(2), 1.0);
  const CommunicationGraph star({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {1, 1, 1});
  EXPECT_TRUE(star.isCentralized());
}

void expectRejected(std::vector<std::vector<double>> a, std::vector<double> b,
                    const std::string& needle) {
  test::expectInvalidArgument([&] { CommunicationGraph g(std::move(a), std::move(b)); }, needle);
}

TEST(CommunicationGraph, RejectsUnreachableAgentsSelfLoopsAndBadWeights) {
  expectRejected({{0, 0, 0}, {1, 0, 0}, {0, 0, 0}}, {1, 0, 0}, "agent 2 is not reached");
  // Edges point the wrong way: agent 0 hears agent 1, but nobody feeds agent 1.
  expectRejected({{0, 1}, {0, 0}}, {1, 0}, "agent 1 is not reached");
  expectRejected({{1, 0}, {0, 0}}, {1, 1}, "adjacency[0][0]");
  expectRejected({{0, -1}, {0, 0}}, {1, 1}, "adjacency[0][1]");
  expectRejected({{0, 0}, {0, 0}}, {1, NAN}, "leader[1]");
  expectRejected({{0, 0}}, {1, 1}, "adjacency: has 1 rows");
}

}  // namespace
}  // namespace coop
