// Scenario files: the shipped ones load; every kind of bad input is refused naming the file,
// the key and the value.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "coop/core/scenario/scenario.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

std::string scenarioPath(const std::string& name) {
  return test::sourcePath("scenarios/" + name);
}

// Writes an edited copy of centralized.yaml beside the shipped files (so arm_file resolves) and
// returns the error loading it gives.
std::string errorOfEdits(const std::string& name,
                         const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = test::readFile(scenarioPath("centralized.yaml"));
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    if (at == std::string::npos) {
      return "(test bug: '" + from + "' not in centralized.yaml)";
    }
    text.replace(at, from.size(), to);
  }
  const std::string path = std::string(COOP_TEST_TMP_DIR) + "/" + name;
  std::ofstream(path) << text;
  // The arm file is found relative to the scenario: point it at the shipped one.
  try {
    loadScenario(path, {"arm_file=" + test::sourcePath("scenarios/arms/phantom_omni.yaml")});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(loaded without error)";
}

std::string errorOfEdit(const std::string& name, const std::string& from, const std::string& to) {
  return errorOfEdits(name, {{from, to}});
}

void expectError(const std::string& name, const std::string& from, const std::string& to,
                 const std::string& expected) {
  const std::string error = errorOfEdit(name, from, to);
  EXPECT_NE(error.find(expected), std::string::npos)
      << "expected: " << expected << "\n     got: " << error;
  EXPECT_NE(error.find(name), std::string::npos) << "the file is not named: " << error;
}

TEST(Scenario, ShippedFilesLoadWithThePapersParameters) {
  const Scenario c = loadScenario(scenarioPath("centralized.yaml"));
  EXPECT_EQ(c.name, "centralized");
  EXPECT_EQ(c.law, ControlLaw::kAdmittanceNtsm);
  EXPECT_EQ(c.agentCount(), 3u);
  EXPECT_EQ(c.admittance.stiffness, Vec6::Constant(60.0));
  EXPECT_NEAR(c.admittance.damping(0), 2 * std::sqrt(60.0), 1e-12);
  EXPECT_EQ(c.ntsm.alpha(), 5.0 / 3.0);
  EXPECT_EQ(c.ntsm.kappa, 10.0);
  EXPECT_EQ(c.ntsm.switching_sharpness, 200.0);
  EXPECT_EQ(c.arm.plant_model_error_scale, 0.8);
  EXPECT_EQ(c.trajectory.waypoints_m.size(), 4u);

  const Scenario i = loadScenario(scenarioPath("impedance.yaml"));
  EXPECT_EQ(i.law, ControlLaw::kImpedance);
  EXPECT_EQ(i.admittance.stiffness, c.admittance.stiffness);  // same gains as the admittance

  const Scenario d = loadScenario(scenarioPath("decentralized.yaml"));
  EXPECT_TRUE(d.delay_enabled);
  EXPECT_EQ(d.delay.mean_s, 0.1);
  EXPECT_EQ(d.delay.amplitude_s, 0.025);
  EXPECT_EQ(d.leader, (std::vector<double>{1, 0, 0}));
  EXPECT_NEAR(d.trajectory.orientation.w(), 0.96, 0.005);

  EXPECT_EQ(loadScenario(scenarioPath("four_arms.yaml")).agentCount(), 4u);
}

TEST(Scenario, OverridesEditTheFileBeforeItIsRead) {
  const Scenario s = loadScenario(
      scenarioPath("centralized.yaml"),
      {"plant.coulomb_smoothing_rad_s=0.001", "agents.1.grasp_offset_m=[0.04, 0.03, 0]"});
  EXPECT_EQ(s.coulomb_smoothing_rad_s, 0.001);
  EXPECT_EQ(s.agents[1].grasp_offset_m, Vec3(0.04, 0.03, 0.0));
  EXPECT_THROW(loadScenario(scenarioPath("centralized.yaml"), {"plant.no_such_key=1"}),
               ConfigError);
  EXPECT_THROW(loadScenario(scenarioPath("centralized.yaml"), {"no_equals_sign"}), ConfigError);
}

TEST(Scenario, RefusesMissingKeysAndWrongTypes) {
  expectError("missing_key.yaml", "  k_s: 200.0\n", "", "ntsm.k_s: missing (required)");
  expectError("wrong_type.yaml", "  kappa: 10.0", "  kappa: [10.0]",
              "ntsm.kappa: expected a number, found a list");
  expectError("text_number.yaml", "mass_kg: 0.1 ", "mass_kg: heavy ",
              "object.mass_kg: expected a finite number, found 'heavy'");
  expectError("bad_bool.yaml", "  friction: true", "  friction: maybe",
              "plant.friction: expected true or false, found 'maybe'");
  expectError("typo.yaml", "  duration_s: 35.0", "  duraton_s: 35.0",
              "timing.duraton_s: unknown key");
  expectError("controller.yaml", "controller: admittance_ntsm", "controller: pid",
              "controller: must be one of: admittance_ntsm, impedance, found 'pid'");
}

// The scenario's `controller` words are the control-law table's, each loading as its own law.
TEST(Scenario, EveryControlLawOfTheTableIsAScenarioWord) {
  for (const ControlLawRow& row : controlLawRows()) {
    const std::string name = std::string("law_") + row.name + ".yaml";
    EXPECT_EQ(
        errorOfEdit(name, "controller: admittance_ntsm", std::string("controller: ") + row.name),
        "(loaded without error)");
    const Scenario s =
        loadScenario(std::string(COOP_TEST_TMP_DIR) + "/" + name,
                     {"arm_file=" + test::sourcePath("scenarios/arms/phantom_omni.yaml")});
    EXPECT_EQ(s.law, row.id);
    EXPECT_STREQ(s.controllerName(), row.name);
  }
}

// The graph a law asks for is its row's (control_law.hpp): the impedance baseline tracks the
// leader directly, so an agent that hears a neighbour cannot run it; the paper's law can.
TEST(Scenario, RefusesAGraphTheControlLawCannotRunOn) {
  const std::string chain_from = "    - [0, 0, 0]\n    - [0, 0, 0]\n";
  const std::string chain_to = "    - [0, 0, 0]\n    - [1, 0, 0]\n";
  EXPECT_EQ(errorOfEdits("ntsm_chain.yaml", {{chain_from, chain_to}}), "(loaded without error)");
  const std::string error = errorOfEdits(
      "impedance_chain.yaml",
      {{chain_from, chain_to}, {"controller: admittance_ntsm", "controller: impedance"}});
  EXPECT_NE(error.find("impedance_chain.yaml: graph: the impedance controller tracks the "
                       "leader's trajectory directly, so it needs leader weight b_i > 0 and no "
                       "neighbours (agent 1 has not)"),
            std::string::npos)
      << error;
}

TEST(Scenario, RefusesNonPositiveGains) {
  expectError("stiffness.yaml", "stiffness: [60.0, 60.0, 60.0,", "stiffness: [60.0, -60.0, 60.0,",
              "admittance.stiffness[1]: must be in (0, 100000] N/m and N m/rad, found '-60.0'");
  expectError("kappa.yaml", "  kappa: 10.0", "  kappa: 0.0",
              "ntsm.kappa: must be in (0, 10000] m/s^2, found '0.0'");
  expectError("beta.yaml", "  beta: 1.0", "  beta: -1.0",
              "ntsm.beta: must be in (0, 1000], found '-1.0'");
  expectError("mass.yaml", "mass_kg: 0.1 ", "mass_kg: 0 ",
              "object.mass_kg: must be in (0, 100] kg, found '0'");
}

TEST(Scenario, RefusesAnAlphaThatIsNotARatioOfAdjacentOddNumbersInOneTwo) {
  expectError("alpha_even.yaml", "alpha_numerator_p: 5", "alpha_numerator_p: 4",
              "ntsm: alpha: 4/3 is not");
  expectError("alpha_gap.yaml", "alpha_numerator_p: 5", "alpha_numerator_p: 7",
              "ntsm: alpha: 7/3 is not");
  expectError("alpha_fraction.yaml", "alpha_numerator_p: 5", "alpha_numerator_p: 5.5",
              "ntsm.alpha_numerator_p: expected a whole number");
}

TEST(Scenario, RefusesAGraphWithAnAgentNotReachedFromTheLeader) {
  expectError("unreached.yaml", "leader: [1, 1, 1]", "leader: [1, 1, 0]",
              "graph: agent 2 is not reached from the leader");
  expectError("short_leader.yaml", "leader: [1, 1, 1]", "leader: [1, 1]",
              "graph.leader: has 2 entries for 3 agents");
}

TEST(Scenario, RefusesWaypointsOutsideTheWorkspace) {
  expectError("far.yaml", "    - [0.02, 0.0, 0.06]", "    - [0.02, 0.0, 0.6]",
              "trajectory.waypoints_m[1]: outside the workspace: agent 0");
  // Within reach of agent 0, but only with its elbow folded past the device's stop.
  expectError(
      "elbow.yaml", "    - [0.02, 0.0, 0.06]", "    - [0.0, -0.15, 0.1]",
      "trajectory.waypoints_m[1]: outside the workspace: agent 0 would hold its grasp at (0, "
      "-0.1, 0.1) m in its frame, needing an elbow angle q3 - q2 = -1.2");
}

TEST(Scenario, RefusesRealTimeTimingThatCannotWork) {
  expectError("window.yaml", "  answer_window: 0.9", "  answer_window: 1.5",
              "realtime.answer_window: must be in (0, 1) period, found '1.5'");
  expectError("phase.yaml", "  agent_phase: 0.1", "  agent_phase: 0.95",
              "realtime.agent_phase: agents would wake at 0.95");
  expectError("stale.yaml", "  stale_periods: 3", "  stale_periods: 0",
              "realtime.stale_periods: must be in [1, 1000], found '0'");
  expectError("priority.yaml", "  agent_priority: 70", "  agent_priority: 120",
              "realtime.agent_priority: must be in [1, 99], found '120'");
  expectError("recorder.yaml", "  recorder_priority: 20", "  recorder_priority: 75",
              "realtime.recorder_priority: must be below the control path's priorities "
              "(simulator 80, agents 70), found 75");
  expectError("threads.yaml", "  participant_threads: inherit", "  participant_threads: later",
              "realtime.participant_threads: must be one of: inherit, set_after, found 'later'");
  expectError("cpus.yaml", "  agent_cpus: []", "  agent_cpus: [0, 1.5]",
              "realtime.agent_cpus[1]: expected a whole number in [0, 1023], found '1.5'");
}

TEST(Scenario, SensorRateMustDivideTheControlRateAndTheInjectedDelayBeValid) {
  expectError("sensor.yaml", "  sensor_rate_hz: 1000", "  sensor_rate_hz: 300",
              "realtime.sensor_rate_hz: must divide the control rate 1000 Hz by a whole number, "
              "found 300");
  expectError("sensor_fast.yaml", "  sensor_rate_hz: 1000", "  sensor_rate_hz: 2000",
              "realtime.sensor_rate_hz: must divide the control rate");
  expectError("injected.yaml", "    amplitude_s: 0.0            #", "    amplitude_s: 0.5 #",
              "realtime.injected_delay.amplitude_s: exceeds mean_s");
  const Scenario s =
      loadScenario(scenarioPath("centralized.yaml"),
                   {"realtime.sensor_rate_hz=250", "realtime.injected_delay.mean_s=0.3"});
  EXPECT_EQ(s.realtime.sensor_period_steps, 4);
  EXPECT_DOUBLE_EQ(s.realtime.injected_delay.mean_s, 0.3);
  const YAML::Node written = YAML::Load(effectiveScenarioYaml(s));
  EXPECT_EQ(written["realtime"]["sensor_rate_hz"].as<double>(), 250.0);
  EXPECT_EQ(written["realtime"]["injected_delay"]["mean_s"].as<double>(), 0.3);
}

TEST(Scenario, RefusesAMissingFileAndAMissingArmFile) {
  try {
    loadScenario("/nonexistent/case.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/case.yaml: cannot be opened"),
              std::string::npos);
  }
  try {
    loadScenario(scenarioPath("centralized.yaml"), {"arm_file=arms/missing.yaml"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("arm_file: "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.yaml: cannot be opened"), std::string::npos)
        << e.what();
  }
}

// A device or a directory where a file belongs is refused by name (/dev/zero would be read
// forever).
TEST(Scenario, ADeviceOrADirectoryWhereAFileBelongsIsNamed) {
  for (const char* path : {"/dev/zero", "/tmp"}) {
    try {
      loadScenario(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(path) + " is not a file"), std::string::npos)
          << e.what();
    }
    try {
      loadScenario(scenarioPath("centralized.yaml"), {std::string("arm_file=") + path});
      ADD_FAILURE() << "arm_file " << path << " loaded";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("arm_file: " + std::string(path) + " is not a file"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(Scenario, AFaultScenarioExtendsItsBaseAndDeclaresTheLostAgent) {
  const Scenario base = loadScenario(scenarioPath("four_arms.yaml"));
  const Scenario s = loadScenario(scenarioPath("faults/four_arms_release.yaml"));
  EXPECT_EQ(s.name, "four_arms_release");
  EXPECT_EQ(s.agentCount(), 4u) << "the base's agents";
  EXPECT_EQ(s.arm.parameters.l1_m, base.arm.parameters.l1_m)
      << "the base's arm_file, found from the base";
  ASSERT_EQ(s.faults.lost_agents.size(), 1u);
  EXPECT_EQ(s.faults.lost_agents[0].agent, 1u) << "agent 2, 0-based";
  EXPECT_EQ(s.faults.lost_agents[0].variant, AgentFault::Variant::kRelease);
  EXPECT_DOUBLE_EQ(s.faults.lost_agents[0].time_s, 5.0);
  EXPECT_TRUE(base.faults.lost_agents.empty());
  // The recorded configuration has the fault and loads back to it.
  const std::string text = canonicalScenarioYaml(s);
  EXPECT_NE(text.find("lost_agents"), std::string::npos) << text;
  EXPECT_EQ(canonicalScenarioYaml(base).find("faults"), std::string::npos)
      << "a scenario without faults writes no section";
}

TEST(Scenario, RefusesABadFaultNamingItsField) {
  const std::string fault = scenarioPath("faults/three_arms_hold.yaml");
  const auto error = [&](const std::string& edit) {
    try {
      loadScenario(fault, {edit});
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(loaded without error)");
  };
  EXPECT_NE(error("faults.lost_agents.0.agent=4")
                .find("three_arms_hold.yaml: faults.lost_agents[0].agent: 4 is not an agent"),
            std::string::npos)
      << error("faults.lost_agents.0.agent=4");
  EXPECT_NE(error("faults.lost_agents.0.time_s=40").find("faults.lost_agents[0].time_s: 40"),
            std::string::npos)
      << error("faults.lost_agents.0.time_s=40");
  EXPECT_NE(error("faults.lost_agents.0.variant=drop").find("variant"), std::string::npos)
      << error("faults.lost_agents.0.variant=drop");
}

TEST(Scenario, AnExtendsCycleOrAMissingBaseIsNamed) {
  const std::string dir = std::string(COOP_TEST_TMP_DIR) + "/extends";
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/a.yaml") << "extends: b.yaml\nname: a\n";
  std::ofstream(dir + "/b.yaml") << "extends: a.yaml\nname: b\n";
  std::ofstream(dir + "/c.yaml") << "extends: missing.yaml\nname: c\n";
  std::ofstream(dir + "/d.yaml") << "extends: /dev/zero\nname: d\n";  // would never end
  for (const auto& [file, needle] : {std::pair<std::string, std::string>{"a.yaml", "a cycle?"},
                                     {"c.yaml", "missing.yaml: cannot be opened"},
                                     {"d.yaml", "/dev/zero is not a file"}}) {
    try {
      loadScenario(dir + "/" + file);
      ADD_FAILURE() << file << " loaded";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file + ": extends:"), std::string::npos) << e.what();
    }
  }
}

TEST(Scenario, EffectiveConfigurationRecordsTheResolvedValues) {
  const Scenario s = loadScenario(scenarioPath("decentralized.yaml"), {"timing.duration_s=5"});
  const std::string yaml = effectiveScenarioYaml(s);
  const YAML::Node node = YAML::Load(yaml);
  EXPECT_EQ(node["timing"]["duration_s"].as<double>(), 5.0);
  EXPECT_EQ(node["arm"]["dynamics"]["mass_be_kg"].as<double>(), 0.2359);
  EXPECT_EQ(node["communication_delay"]["mean_s"].as<double>(), 0.1);
  EXPECT_EQ(node["graph"]["adjacency"][2][1].as<double>(), 1.0);
  EXPECT_FALSE(node["arm_file"].IsDefined()) << "the arm is inline: the folder can move";
  EXPECT_FALSE(node["overrides"].IsDefined()) << "the overrides are in the values (and a comment)";
  EXPECT_NE(
      yaml.find("# Effective configuration of a run: " + s.path + " --set timing.duration_s=5\n"),
      std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("Digest " + digestText(scenarioDigest(s))), std::string::npos) << yaml;
}

// Writes `text` to a file in a folder of its own (no arms/ beside it) and returns the path.
std::string writeAlone(const std::string& folder, const std::string& text) {
  const std::string dir = std::string(COOP_TEST_TMP_DIR) + "/" + folder;
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/scenario.yaml") << text;
  return dir + "/scenario.yaml";
}

// The run folder's scenario.yaml loads back, from anywhere, to the same configuration.
TEST(Scenario, TheEffectiveConfigurationLoadsBackToTheSameScenario) {
  const std::vector<std::string> overrides = {
      "timing.duration_s=2.5", "plant.coulomb_smoothing_rad_s=0.003", "object.mass_kg=0.13",
      "arm.plant_model_error_scale=0.9", "realtime.sensor_rate_hz=500"};
  for (const char* name :
       {"centralized.yaml", "decentralized.yaml", "impedance.yaml", "four_arms.yaml"}) {
    const Scenario first = loadScenario(scenarioPath(name), overrides);
    EXPECT_EQ(first.arm.plant_model_error_scale, 0.9) << name;
    const std::string path = writeAlone(std::string("moved_") + name, effectiveScenarioYaml(first));
    const Scenario again = loadScenario(path);
    EXPECT_EQ(canonicalScenarioYaml(again), canonicalScenarioYaml(first)) << name;
    EXPECT_EQ(scenarioDigest(again), scenarioDigest(first)) << name;
    EXPECT_TRUE(again.arm_file_path.empty()) << name;
    EXPECT_EQ(again.realtime.sensor_period_steps, 2) << name;
    EXPECT_EQ(again.trajectory.orientation.coeffs(), first.trajectory.orientation.coeffs());
    EXPECT_EQ(again.agents.back().base_frame.pointToWorld(Vec3::Zero()),
              first.agents.back().base_frame.pointToWorld(Vec3::Zero()));
    // An inline arm takes `arm.` overrides as any other key.
    const Scenario edited = loadScenario(path, {"arm.dynamics.mass_a_kg=0.03"});
    EXPECT_EQ(edited.arm.parameters.mass_a_kg, 0.03);
    EXPECT_NE(scenarioDigest(edited), scenarioDigest(first));
  }
}

TEST(Scenario, TheDigestLeavesOutHowEachHostPlacesAndRanksItsThreads) {
  // Nodes on two hosts, one pinning its threads and ranking them otherwise, run one scenario.
  const Scenario here = loadScenario(scenarioPath("centralized.yaml"));
  const Scenario there = loadScenario(
      scenarioPath("centralized.yaml"),
      {"realtime.simulator_priority=90", "realtime.agent_priority=60",
       "realtime.recorder_priority=10", "realtime.participant_threads=set_after",
       "realtime.simulator_cpus=[1]", "realtime.agent_cpus=[0, 1]", "realtime.recorder_cpus=[0]"});
  EXPECT_EQ(scenarioDigest(there), scenarioDigest(here));
  EXPECT_NE(canonicalScenarioYaml(there), canonicalScenarioYaml(here)) << "the record keeps them";
  // What the nodes must agree on still counts.
  const Scenario later =
      loadScenario(scenarioPath("centralized.yaml"), {"realtime.stale_periods=7"});
  EXPECT_NE(scenarioDigest(later), scenarioDigest(here));
}

TEST(Scenario, TheDigestFollowsTheValuesNotTheFileNames) {
  const Scenario a = loadScenario(scenarioPath("centralized.yaml"), {"timing.duration_s=3"});
  const Scenario b = loadScenario(scenarioPath("centralized.yaml"), {"timing.duration_s=3.0"});
  const Scenario c = loadScenario(scenarioPath("centralized.yaml"), {"timing.duration_s=3.001"});
  EXPECT_EQ(scenarioDigest(a), scenarioDigest(b));
  EXPECT_NE(scenarioDigest(a), scenarioDigest(c));
  EXPECT_EQ(digestText(0x1234abcdull), "000000001234abcd");
}

TEST(Scenario, WantsExactlyOneArm) {
  const Scenario s = loadScenario(scenarioPath("centralized.yaml"));
  std::string both = effectiveScenarioYaml(s) + "arm_file: arms/phantom_omni.yaml\n";
  std::string error;
  try {
    loadScenario(writeAlone("both_arms", both));
  } catch (const ConfigError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("scenario.yaml: arm_file: expected either arm_file (a path) or an inline "
                       "arm: mapping"),
            std::string::npos)
      << error;
  error.clear();
  try {
    loadScenario(writeAlone("inline_arm", effectiveScenarioYaml(s)),
                 {"arm.dynamics.inertia_kg_m2.be_xx=1e308"});
  } catch (const ConfigError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("inline_arm/scenario.yaml: arm.dynamics.inertia_kg_m2.be_xx: must be in "
                       "(0, 10] kg m^2, found '1e308'"),
            std::string::npos)
      << error;
}

std::string overrideError(const std::vector<std::string>& overrides) {
  try {
    loadScenario(scenarioPath("centralized.yaml"), overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(loaded without error)";
}

// The values that made every number of a run NaN, or a run that never ends, are refused with
// the file, the key, the value and readable bounds.
TEST(Scenario, RefusesImplausibleValuesNamingTheBounds) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"arm.dynamics.inertia_kg_m2.a_xx=1e308",
       "arm_file: " + scenarioPath("arms/phantom_omni.yaml") +
           ": dynamics.inertia_kg_m2.a_xx: must be in (0, 10] kg m^2, found '1e308'"},
      {"arm.plant_model_error_scale=1e308",
       "phantom_omni.yaml: plant_model_error_scale: must be in (0, 10], found '1e308'"},
      {"arm.dynamics.l5_m=-1e308",
       "phantom_omni.yaml: dynamics.l5_m: must be in [-10, 10] m, found "
       "'-1e308'"},
      {"timing.control_rate_hz=1e308",
       "centralized.yaml: timing.control_rate_hz: must be in [1, 100000] Hz, found '1e308'"},
      {"timing.control_rate_hz=1e9",
       "centralized.yaml: timing.control_rate_hz: must be in [1, 100000] Hz, found '1e9'"},
      {"object.mass_kg=1e5", "object.mass_kg: must be in (0, 100] kg, found '1e5'"},
      {"agents.0.grasp_offset_m=[0, -5, 0]",
       "agents[0].grasp_offset_m[1]: must be in [-1, 1] m, found '-5'"},
      {"communication_delay.seed=-1", "communication_delay.seed: must be in [0, 9.0072e+15]"},
  };
  for (const auto& [override_text, expected] : cases) {
    const std::string error = overrideError({override_text});
    EXPECT_NE(error.find(expected), std::string::npos)
        << override_text << "\n expected: " << expected << "\n      got: " << error;
    EXPECT_LT(error.size(), 300u) << "a readable message: " << error;
  }
  // Each rate is plausible, but together they give 3.6e8 steps.
  EXPECT_NE(overrideError({"timing.control_rate_hz=100000", "timing.duration_s=3600",
                           "realtime.sensor_rate_hz=100000"})
                .find("timing.duration_s: with control_rate_hz 100000 gives 3.6e+08 steps; a run "
                      "has 1 to 1e+07"),
            std::string::npos);
  EXPECT_NE(overrideError({"arm.no_such=1"}).find("no such key 'no_such'"), std::string::npos);
}

// Every number of every table has finite bounds and a reason, and the shipped files lie within.
TEST(Scenario, EveryParameterHasARangeWithAReason) {
  auto rows = scenarioSchema();
  const auto arm = phantomOmniArmSchema();
  rows.insert(rows.end(), arm.begin(), arm.end());
  EXPECT_GT(rows.size(), 80u);
  for (const schema::RowDescription& r : rows) {
    if (!r.range.empty()) {
      EXPECT_EQ(r.range.find("any"), std::string::npos) << r.key;
      EXPECT_GT(std::string(r.why).size(), 10u) << r.key << " has no reason for its range";
    }
  }
  EXPECT_EQ(schema::closed(1, 99, "").text(""), "[1, 99]");
  EXPECT_EQ(schema::positiveUpTo(100, "").text("kg"), "(0, 100] kg");
}
}  // namespace
}  // namespace coop
