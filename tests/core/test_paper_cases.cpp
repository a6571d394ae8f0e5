// The paper's claims (section IV.B) on the shipped scenario files, and the plant's numerical
// accuracy over a whole scenario. Slow (label "slow"): each case simulates 35 s.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "coop/core/run/closed_loop.hpp"
#include "coop/core/run/run_scenario.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

Scenario scenario(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return loadScenario(test::sourcePath("scenarios/" + name + ".yaml"), overrides);
}

nlohmann::json run(const Scenario& s, const std::string& folder_name) {
  return runScenario(s, std::string(COOP_TEST_TMP_DIR) + "/" + folder_name);
}

TEST(PaperCases, NtsmTracksItsReferenceFarBetterThanImpedanceTracksItsDesiredTrajectory) {
  // Same trajectory, forces, plant and gains; the claim of Fig. 6 against Figs. 4 and 5.
  const nlohmann::json ntsm = run(scenario("centralized"), "ratio_centralized");
  const nlohmann::json impedance = run(scenario("impedance"), "ratio_impedance");
  for (std::size_t i = 0; i < 3; ++i) {
    const double ntsm_rms = ntsm["agents"][i]["rms_actual_vs_reference_m"];
    const double impedance_rms = impedance["agents"][i]["rms_actual_vs_desired_m"];
    EXPECT_GE(impedance_rms / ntsm_rms, 5.0)
        << "agent " << i + 1 << ": " << impedance_rms << " m vs " << ntsm_rms << " m";
  }
}

TEST(PaperCases, ReferencesSettleAtTheAdmittanceStaticDeflectionUnderEveryPulse) {
  const nlohmann::json summary = run(scenario("centralized"), "settle_centralized");
  ASSERT_EQ(summary["pulses"].size(), 3u);
  for (const auto& pulse : summary["pulses"]) {
    for (const auto& r : pulse["references"]) {
      EXPECT_LT(r["relative_error"].get<double>(), 0.05) << pulse.dump();
      EXPECT_GT(std::abs(r["predicted_deflection_m"][0].get<double>()) +
                    std::abs(r["predicted_deflection_m"][1].get<double>()) +
                    std::abs(r["predicted_deflection_m"][2].get<double>()),
                1e-3);  // a real deflection: |h| / (N K) = 1 / 180 m
    }
  }
}

TEST(PaperCases, DecentralizedDelayedChainFollowsTheObjectWithinTwiceTheCentralizedError) {
  const nlohmann::json centralized = run(scenario("centralized"), "chain_centralized");
  const nlohmann::json decentralized = run(scenario("decentralized"), "chain_decentralized");
  const double c = centralized["object"]["object_rms_vs_desired_m"];
  const double d = decentralized["object"]["object_rms_vs_desired_m"];
  EXPECT_LE(d, 2.0 * c) << "decentralized " << d << " m, centralized " << c << " m";
  EXPECT_EQ(decentralized["dropped_delay_samples"].get<int>(), 0);
}

TEST(PaperCases, NoJointSitsAtItsTorqueLimitForMoreThanOnePercentOfTheRun) {
  for (const char* name : {"centralized", "impedance", "decentralized"}) {
    const nlohmann::json summary = run(scenario(name), std::string("saturation_") + name);
    for (const auto& a : summary["agents"]) {
      EXPECT_LE(a["saturation_fraction"].get<double>(), 0.01) << name << " agent " << a["agent"];
      EXPECT_EQ(a["singular_steps"].get<int>(), 0) << name;
    }
    EXPECT_LT(summary["max_constraint_violation_m"].get<double>(), 1e-9) << name;
  }
}

TEST(PaperCases, RunsAreBitIdenticalForTheSameInput) {
  const Scenario s = scenario("decentralized", {"timing.duration_s=3"});
  run(s, "determinism_a");
  run(s, "determinism_b");
  const std::string a =
      test::readFile(std::string(COOP_TEST_TMP_DIR) + "/determinism_a/timeseries.csv");
  const std::string b =
      test::readFile(std::string(COOP_TEST_TMP_DIR) + "/determinism_b/timeseries.csv");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_TRUE(a == b);
}

// Largest difference in any tip or object position between two runs of the same scenario [m].
double largestDifference(const Scenario& a, const Scenario& b) {
  ClosedLoop left(a), right(b);
  double worst = 0.0;
  while (!left.done()) {
    left.step();
    right.step();
    worst = std::max(worst, (left.objectActual().position - right.objectActual().position).norm());
    for (std::size_t i = 0; i < left.agentCount(); ++i) {
      worst = std::max(worst, (left.agent(i).actual - right.agent(i).actual).norm());
    }
  }
  return worst;
}

// A recorded figure keeps three significant digits, however small.
std::string scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3e", value);
  return text;
}

TEST(PaperCases, HalvingThePhysicsStepChangesTheResultByLessThanAMicrometre) {
  const double change = largestDifference(scenario("centralized"),
                                          scenario("centralized", {"timing.physics_substeps=4"}));
  EXPECT_LT(change, 1e-6);
  RecordProperty("largest_change_m", scientific(change));
}

TEST(PaperCases, ATenTimesSharperCoulombSmoothingMovesTheTipsBySubMillimetres) {
  // The scenario smooths sgn(qdot) by tanh(qdot / 0.01 rad/s); 0.001 rad/s is ten times sharper.
  const double change = largestDifference(
      scenario("centralized"), scenario("centralized", {"plant.coulomb_smoothing_rad_s=0.001"}));
  EXPECT_GT(change, 1e-6);  // the smoothing matters at all
  EXPECT_LT(change, 1e-3);
  RecordProperty("largest_change_m", scientific(change));
}

}  // namespace
}  // namespace coop
