// A run folder replays: `coop run <run>/scenario.yaml` gives the same timeseries.csv byte for
// byte, wherever the folder was moved. And a run stops on its first non-finite number, naming
// the step and the quantity, instead of writing NaN rows to the end.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "coop/core/run/finite_check.hpp"
#include "coop/core/run/run_folder.hpp"
#include "coop/core/run/run_scenario.hpp"
#include "test_support.hpp"

namespace coop {
namespace {

std::string tmp(const std::string& relative) {
  return std::string(COOP_TEST_TMP_DIR) + "/" + relative;
}

std::vector<std::string> shippedScenarios() {
  std::vector<std::string> paths;
  for (const auto& entry :
       std::filesystem::recursive_directory_iterator(test::sourcePath("scenarios"))) {
    if (entry.path().extension() == ".yaml" && entry.path().parent_path().filename() != "arms") {
      paths.push_back(entry.path().string());
    }
  }
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(Replay, ARunFolderReplaysByteForByteFromWhereverItIsMoved) {
  // Overrides of the scenario and of its arm file, so both must be in the recorded file.
  const std::vector<std::string> overrides = {
      "timing.duration_s=0.6", "plant.coulomb_smoothing_rad_s=0.02", "object.mass_kg=0.11",
      "arm.plant_model_error_scale=0.85", "external_force.pulses.0.start_s=0.1"};
  const std::vector<std::string> paths = shippedScenarios();
  ASSERT_GE(paths.size(), 8u) << "the paper's cases, four arms and scenarios/faults";
  for (const std::string& path : paths) {
    const std::string name = std::filesystem::path(path).stem().string();
    std::vector<std::string> edits = overrides;
    if (path.find("/faults/") != std::string::npos) {
      edits.push_back("faults.lost_agents.0.time_s=0.3");  // within the shortened run
      if (name.find("rejoin") != std::string::npos) {
        edits.push_back("faults.lost_agents.0.rejoin_after_s=0");  // in process: no restart
      }
    }
    const Scenario original = loadScenario(path, edits);
    const std::string first = tmp("replay/" + name + "/first");
    runScenario(original, first);
    // The folder moves somewhere else (no arms/ beside it) before it is replayed.
    const std::string moved = tmp("replay/" + name + "/moved");
    std::filesystem::create_directories(moved);
    std::filesystem::copy_file(first + "/scenario.yaml", moved + "/scenario.yaml",
                               std::filesystem::copy_options::overwrite_existing);
    const Scenario replayed = loadScenario(moved + "/scenario.yaml");
    const std::string second = tmp("replay/" + name + "/second");
    runScenario(replayed, second);
    const std::string a = test::readFile(first + "/timeseries.csv");
    const std::string b = test::readFile(second + "/timeseries.csv");
    EXPECT_GT(a.size(), 10000u) << name;
    EXPECT_TRUE(a == b) << name << ": the replay differs";
    EXPECT_EQ(scenarioDigest(replayed), scenarioDigest(original)) << name;
    EXPECT_EQ(canonicalScenarioYaml(replayed), canonicalScenarioYaml(original)) << name;
  }
}

// The time series marks the steps an arm ran on a safe torque: in process only a lost agent's,
// from its loss on (its arm gets the held command and then the safe torque, as over a network).
TEST(Replay, TheTimeSeriesMarksTheStepsOnTheSafeTorque) {
  const Scenario s = loadScenario(test::sourcePath("scenarios/faults/four_arms_hold.yaml"),
                                  {"timing.duration_s=0.6", "faults.lost_agents.0.time_s=0.3"});
  const std::string folder = tmp("replay/safe_torque");
  runScenario(s, folder);
  std::istringstream csv(test::readFile(folder + "/timeseries.csv"));
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> header;
  std::istringstream names(line);
  for (std::string name; std::getline(names, name, ',');) {
    header.push_back(name);
  }
  std::vector<std::size_t> safe;
  for (int arm = 1; arm <= 4; ++arm) {
    const auto it =
        std::find(header.begin(), header.end(), "a" + std::to_string(arm) + "_safe_torque");
    ASSERT_NE(it, header.end()) << "arm " << arm;
    safe.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> cells;
    std::istringstream values(line);
    for (std::string v; std::getline(values, v, ',');) {
      cells.push_back(v);
    }
    ASSERT_EQ(cells.size(), header.size());
    for (std::size_t i = 0; i < safe.size(); ++i) {
      const bool lost = i == 1 && rows >= 300;  // step 300 at 1 kHz: t = 0.3 s
      EXPECT_EQ(cells[safe[i]], lost ? "1" : "0") << "arm " << i + 1 << " at step " << rows;
    }
    ++rows;
  }
  EXPECT_EQ(rows, 600);
}

// The header is scripts/run_folder.json's columns, which the Python tools read by; each row has
// as many values; summary.json carries the format's version.
TEST(Replay, TheRunFolderIsInItsDeclaredFormat) {
  const Scenario s =
      loadScenario(test::sourcePath("scenarios/centralized.yaml"), {"timing.duration_s=0.01"});
  const std::string folder = tmp("replay/format");
  runScenario(s, folder);
  const std::vector<std::string> declared = timeseriesColumns(3, 3);
  ASSERT_EQ(declared.size(), 10u + 3u * 31u);
  EXPECT_EQ(declared.front(), "time_s");
  EXPECT_EQ(declared.back(), "a3_safe_torque");
  std::string expected;
  for (const std::string& name : declared) {
    expected += (expected.empty() ? "" : ",") + name;
  }
  std::istringstream csv(test::readFile(folder + "/timeseries.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, expected);
  int rows = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1,
              declared.size())
        << "row " << rows;
    ++rows;
  }
  EXPECT_EQ(rows, 10);
  const nlohmann::json summary = nlohmann::json::parse(test::readFile(folder + "/summary.json"));
  EXPECT_EQ(summary.at(runFolderVersionKey()).get<int>(), runFolderVersion());
  EXPECT_EQ(runFolderVersion(), 2);
}

TEST(Replay, TheCheckNamesTheFirstNonFiniteQuantityOfAStep) {
  StepRecord step;
  step.agents.resize(3);
  for (AgentRecord& a : step.agents) {
    a.torque_commanded.setZero(3);
    a.torque_applied.setZero(3);
  }
  EXPECT_FALSE(firstNonFinite(step));
  step.agents[1].torque_commanded(2) = std::numeric_limits<double>::quiet_NaN();
  const NonFinite torque = firstNonFinite(step);
  ASSERT_TRUE(torque);
  EXPECT_EQ(describeNonFinite(torque, 12, 0.012),
            "step 12 (t = 0.012 s): agent 2 commanded joint torque is not finite (nan)");
  step.object_actual.orientation.x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(describeNonFinite(firstNonFinite(step), 5, 0.005),
            "step 5 (t = 0.005 s): object pose is not finite (inf)");
  EXPECT_FALSE(nonFiniteTorque(Vec3(0.1, -0.2, 0.0), 0));
  EXPECT_STREQ(nonFiniteTorque(Vec3(0.1, -HUGE_VAL, 0.0), 2).quantity, "commanded joint torque");
}

// Within every range, but the admittance's stiffness over a tiny inertia is unstable at 1 kHz:
// the reference grows by orders of magnitude a step once the force acts, then overflows.
TEST(Replay, ARunThatDivergesStopsAtTheStepWithTheQuantityNamed) {
  const Scenario s = loadScenario(
      test::sourcePath("scenarios/centralized.yaml"),
      {"timing.duration_s=2", "admittance.inertia=[1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6]",
       "admittance.stiffness=[1e5, 1e5, 1e5, 1e5, 1e5, 1e5]",
       "external_force.pulses.0.start_s=0.1"});
  const std::string folder = tmp("diverging");
  std::filesystem::create_directories(folder);
  std::ofstream(folder + "/summary.json") << "{}\n";  // an earlier run's: it must go
  std::string error;
  try {
    runScenario(s, folder);
  } catch (const NonFiniteError& e) {
    error = e.what();
  }
  ASSERT_FALSE(error.empty()) << "the run went to its end";
  EXPECT_NE(error.find("centralized.yaml: the run stopped at step "), std::string::npos) << error;
  EXPECT_NE(error.find("is not finite"), std::string::npos) << error;
  EXPECT_FALSE(std::filesystem::exists(folder + "/summary.json"));
  const std::string csv = test::readFile(folder + "/timeseries.csv");
  const std::size_t rows = static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n'));
  EXPECT_LT(rows, 2001u) << "stopped before the end";
  EXPECT_GT(rows, 100u) << "ran until the force acted";
}

}  // namespace
}  // namespace coop
