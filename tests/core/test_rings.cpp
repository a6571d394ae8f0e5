// N arms around one disc (scenarios/ring_N*.yaml, scripts/make_rings.py): the ring of three is
// the paper's geometry, and the paper's claims still hold with six arms carrying an object six
// thirds as heavy.

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/run/run_scenario.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

nlohmann::json run(const std::string& name, const std::vector<std::string>& overrides,
                   const std::string& folder) {
  const Scenario s = loadScenario(test::sourcePath("scenarios/" + name + ".yaml"), overrides);
  return runScenario(s, std::string(COOP_TEST_TMP_DIR) + "/rings/" + folder);
}

TEST(Rings, TheRingOfThreeIsThePapersCentralizedCase) {
  const nlohmann::json ring = run("ring_3", {"timing.duration_s=3"}, "ring_3");
  const nlohmann::json paper = run("centralized", {"timing.duration_s=3"}, "centralized");
  // The generated geometry is the paper's to 15 significant digits: within a nanometre.
  EXPECT_NEAR(ring["object"]["object_rms_vs_desired_m"].get<double>(),
              paper["object"]["object_rms_vs_desired_m"].get<double>(), 1e-9);
}

TEST(Rings, WithSixArmsNtsmStillTracksFarBetterThanImpedance) {
  const nlohmann::json ntsm = run("ring_6", {}, "ntsm_6");
  const nlohmann::json impedance = run("ring_6", {"controller=impedance"}, "impedance_6");
  ASSERT_EQ(ntsm["agents"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    const double ntsm_rms = ntsm["agents"][i]["rms_actual_vs_reference_m"];
    const double impedance_rms = impedance["agents"][i]["rms_actual_vs_desired_m"];
    // The bound of the three-arm claim (PaperCases): at least five times better.
    EXPECT_GE(impedance_rms / ntsm_rms, 5.0)
        << "agent " << i + 1 << ": " << impedance_rms << " m vs " << ntsm_rms << " m";
    RecordProperty("impedance_over_ntsm_agent_" + std::to_string(i + 1),
                   std::to_string(impedance_rms / ntsm_rms));
  }
}

TEST(Rings, WithSixArmsTheDelayedRingFollowsWithinTwiceTheCentralizedError) {
  const nlohmann::json centralized = run("ring_6", {}, "centralized_6");
  const nlohmann::json ring = run("ring_6_decentralized", {}, "decentralized_6");
  const double c = centralized["object"]["object_rms_vs_desired_m"];
  const double d = ring["object"]["object_rms_vs_desired_m"];
  EXPECT_LE(d, 2.0 * c) << "decentralized " << d << " m, centralized " << c << " m";
  EXPECT_EQ(ring["dropped_delay_samples"].get<int>(), 0);
  RecordProperty("decentralized_over_centralized", std::to_string(d / c));
  for (const auto& a : ring["agents"]) {
    EXPECT_LE(a["saturation_fraction"].get<double>(), 0.01) << "agent " << a["agent"];
  }
}

}  // namespace
}  // namespace coop
