// Agent 2 lost at 5 s, while the object rests at the second waypoint, in the shipped three-arm
// (centralized, decentralized) and four-arm scenarios, for both variants; each run is compared
// with the same scenario without the fault (docs/faults_model.md, "Measured"). Slow (label
// "slow"): every case simulates 2 x 35 s. Each test prints its numbers.

#include <gtest/gtest.h>

#include <cstdio>

#include "agent_loss_metrics.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

constexpr std::size_t kAgent2 = 1;           // agent numbers start at 1
constexpr double kLossTime_s = 5.0;          // the hold at the second waypoint: 4.33 .. 6.33 s
constexpr double kDetectionDelay_s = 0.005;  // a liveliness lease of a few periods at 1 kHz

test::LossMetrics measured(const std::string& name, AgentFault::Variant variant,
                           const AgentLossRule& rule = {}, std::size_t lost = kAgent2) {
  const Scenario s = loadScenario(test::sourcePath("scenarios/" + name + ".yaml"));
  RunFaults faults = test::agentLost(lost, kLossTime_s, variant, kDetectionDelay_s);
  faults.rule = rule;
  const test::LossMetrics m = test::measureLoss(s, faults);
  std::printf("[ measured ] %s, agent %zu lost at %.1f s, %s, detection %.3f s%s: %s\n",
              name.c_str(), lost + 1, kLossTime_s, variantName(variant), kDetectionDelay_s,
              rule.orphan_hears_leader ? "" : ", orphan without the leader",
              test::describe(m).c_str());
  ::testing::Test::RecordProperty("measured", test::describe(m));
  return m;
}

TEST(AgentLossRuns, FourArmsKeepTheObjectWhenAgent2IsLostHoldingOrReleasing) {
  for (const AgentFault::Variant v : {AgentFault::Variant::kHold, AgentFault::Variant::kRelease}) {
    const test::LossMetrics m = measured("four_arms", v);
    EXPECT_TRUE(m.finite);
    EXPECT_LT(m.drop_m, 5e-3) << variantName(v);
    EXPECT_LT(m.peak_deviation_m, 5e-3) << variantName(v);
    EXPECT_LT(m.final_error_m, 1e-3) << variantName(v) << ": carried to the end";
  }
}

// Any one of the four: each set of three grasps left holds the rigid body (docs/faults_model.md,
// section 3), so the target is met whichever arm is lost.
TEST(AgentLossRuns, FourArmsKeepTheObjectWhicheverOtherAgentIsLost) {
  for (const std::size_t lost : {std::size_t{0}, std::size_t{2}, std::size_t{3}}) {
    for (const AgentFault::Variant v :
         {AgentFault::Variant::kHold, AgentFault::Variant::kRelease}) {
      const test::LossMetrics m = measured("four_arms", v, {}, lost);
      const std::string run = "agent " + std::to_string(lost + 1) + ", " + variantName(v);
      EXPECT_TRUE(m.finite) << run;
      EXPECT_LT(m.drop_m, 5e-3) << run;
      EXPECT_LT(m.peak_deviation_m, 5e-3) << run;
      EXPECT_LT(m.final_error_m, 1e-3) << run << ": carried to the end";
    }
  }
}

TEST(AgentLossRuns, ThreeArmsLoseTheObjectsRotationWhetherAgent2HoldsOrReleases) {
  // Two point contacts leave the moment about the line through them to the lost arm; under
  // gravity compensation alone it carries almost none of it, so both variants tip the object
  // (a passive grasp only slows the turn and ends it at a smaller angle).
  for (const char* name : {"centralized", "decentralized"}) {
    for (const AgentFault::Variant v :
         {AgentFault::Variant::kHold, AgentFault::Variant::kRelease}) {
      const test::LossMetrics m = measured(name, v);
      EXPECT_TRUE(m.finite);
      EXPECT_GT(m.peak_turn_deg, 30.0) << name << ", " << variantName(v);
      EXPECT_GT(m.drop_m, 5e-3) << name << ", " << variantName(v);
    }
  }
}

// The four arms in a delayed chain (leader -> 1 -> 2 -> 3 -> 4, the decentralized case's
// delays): losing agent 2 orphans agent 3.
TEST(AgentLossRuns, FourArmChainOrphanTurnsToTheLeaderOrKeepsTheLastEstimate) {
  const Scenario s =
      loadScenario(test::sourcePath("scenarios/four_arms.yaml"),
                   {"graph.leader=[1, 0, 0, 0]",
                    "graph.adjacency=[[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]",
                    "communication_delay.enabled=true", "communication_delay.mean_s=0.1",
                    "communication_delay.amplitude_s=0.025"});
  for (const bool hears_leader : {true, false}) {
    for (const AgentFault::Variant v :
         {AgentFault::Variant::kHold, AgentFault::Variant::kRelease}) {
      RunFaults faults = test::agentLost(kAgent2, kLossTime_s, v, kDetectionDelay_s);
      faults.rule.orphan_hears_leader = hears_leader;
      const test::LossMetrics m = test::measureLoss(s, faults);
      std::printf("[ measured ] four-arm chain, %s, orphan %s: %s\n", variantName(v),
                  hears_leader ? "hears the leader" : "keeps the last estimate",
                  test::describe(m).c_str());
      EXPECT_TRUE(m.finite);
    }
  }
}

TEST(AgentLossRuns, FourArmsReleaseAgainstTheDetectionDelay) {
  const Scenario s = loadScenario(test::sourcePath("scenarios/four_arms.yaml"));
  for (const double delay_s : {0.0, 0.005, 0.02, 0.05, 0.2}) {
    const test::LossMetrics m = test::measureLoss(
        s, test::agentLost(kAgent2, kLossTime_s, AgentFault::Variant::kRelease, delay_s));
    std::printf("[ measured ] four_arms, release, detection %.3f s: %s\n", delay_s,
                test::describe(m).c_str());
    EXPECT_TRUE(m.finite);
  }
}

}  // namespace
}  // namespace coop
