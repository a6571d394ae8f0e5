// Experiment files: a good file expands into its cells in the documented order; every kind of
// bad input is refused with a message naming the file, the key path and the value.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "coop/core/scenario/yaml_reader.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/runtime/experiment_file.hpp"

namespace coop::runtime {
namespace {

const std::string kCentralized = std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml";
const std::string kDecentralized = std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml";

std::string normal(const std::string& path) {
  return std::filesystem::path(path).lexically_normal().string();
}

// A folder per test, so tests run in parallel by `ctest -j` never share a file.
std::string testDir() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(COOP_TEST_TMP_DIR) / "experiment_file" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string writeFile(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << text;
  return path;
}

std::string writeExperiment(const std::string& text) {
  return writeFile(testDir() + "/exp.yaml", text);
}

// The three required keys, for files that test something else.
std::string required() {
  return "name: t\nduration_s: 5\nscenarios: [\"" + kCentralized + "\"]\n";
}

std::string errorOf(const std::string& path) {
  try {
    loadExperiment(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(loaded without error)";
}

// Loads `text` and expects "<file>: <key_path>: ..." containing `problem` and, unless empty,
// ", found <value>" (a scalar quoted, a list as written).
void expectError(const std::string& text, const std::string& key_path, const std::string& problem,
                 const std::string& value) {
  const std::string path = writeExperiment(text);
  const std::string error = errorOf(path);
  const std::string prefix = path + ": " + key_path + ": ";
  EXPECT_EQ(error.rfind(prefix, 0), 0u)
      << "expected the prefix: " << prefix << "\n  got: " << error;
  EXPECT_NE(error.find(problem), std::string::npos)
      << "expected: " << problem << "\n     got: " << error;
  if (!value.empty()) {
    const std::string found = value.front() == '[' ? value : "'" + value + "'";
    EXPECT_NE(error.find(", found " + found), std::string::npos)
        << "the value " << value << " is not named: " << error;
  }
}

using Pairs = std::vector<std::pair<std::string, std::string>>;

TEST(ExperimentFile, MatrixExpandsWithTheFirstKeySlowest) {
  const std::string path = writeExperiment(
      "name: loss-sweep_2\n"
      "description: 0 to 10 % loss\n"
      "duration_s: 20\n"
      "repeats: 3\n"
      "scenarios: [\"" +
      kCentralized +
      "\"]\n"
      "profiles: [udp_loopback]\n"
      "variants:\n"
      "  damping_x2: [\"admittance.damping=[31, 31, 31, 31, 31, 31]\", \"ntsm.beta=2\"]\n"
      "fixed:\n"
      "  load: cpu\n"
      "  variant: damping_x2\n"
      "matrix:\n"
      "  loss_percent: [0, 5, 10]\n"
      "  delay_mean_s: [0, 0.25]\n");
  const Experiment e = loadExperiment(path);
  EXPECT_EQ(e.file, path);
  EXPECT_EQ(e.name, "loss-sweep_2");
  EXPECT_EQ(e.description, "0 to 10 % loss");
  EXPECT_EQ(e.duration_s, 20.0);
  EXPECT_EQ(e.repeats, 3);
  EXPECT_EQ(e.scenarios, std::vector<std::string>{normal(kCentralized)});
  EXPECT_EQ(e.profiles, std::vector<std::string>{"udp_loopback"});
  const std::vector<std::string> overrides = {"admittance.damping=[31, 31, 31, 31, 31, 31]",
                                              "ntsm.beta=2"};
  ASSERT_EQ(e.variants.count("damping_x2"), 1u);
  EXPECT_EQ(e.variants.at("damping_x2"), overrides);

  ASSERT_EQ(e.cells.size(), 6u);
  const std::vector<std::string> ids = {
      "c001-loss_percent=0-delay_mean_s=0",  "c002-loss_percent=0-delay_mean_s=0.25",
      "c003-loss_percent=5-delay_mean_s=0",  "c004-loss_percent=5-delay_mean_s=0.25",
      "c005-loss_percent=10-delay_mean_s=0", "c006-loss_percent=10-delay_mean_s=0.25"};
  const int loss[] = {0, 0, 5, 5, 10, 10};
  const double delay[] = {0.0, 0.25, 0.0, 0.25, 0.0, 0.25};
  for (std::size_t k = 0; k < e.cells.size(); ++k) {
    const ExperimentCell& c = e.cells[k];
    EXPECT_EQ(c.id, ids[k]);
    EXPECT_EQ(c.scenario_file, normal(kCentralized));
    EXPECT_EQ(c.profile, "udp_loopback");
    EXPECT_EQ(c.conditions.loss_percent, loss[k]) << c.id;
    EXPECT_EQ(c.conditions.delay_mean_s, delay[k]) << c.id;
    EXPECT_EQ(c.conditions.load, "cpu") << c.id;
    EXPECT_EQ(c.conditions.variant, "damping_x2") << c.id;
    EXPECT_EQ(c.conditions.mode, "realtime") << c.id;
    EXPECT_EQ(c.conditions.transport, "") << c.id;
    EXPECT_EQ(c.overrides, overrides) << c.id;
  }
  EXPECT_EQ(e.cells[3].varied, (Pairs{{"loss_percent", "5"}, {"delay_mean_s", "0.25"}}));
}

TEST(ExperimentFile, ScenariosAndProfilesNestOutsideTheMatrix) {
  const Experiment e =
      loadExperiment(writeExperiment("name: nest\nduration_s: 2.5\n"
                                     "scenarios: [\"" +
                                     kCentralized + "\", \"" + kDecentralized +
                                     "\"]\n"
                                     "profiles: [shm_best_effort, udp_loopback]\n"
                                     "matrix:\n  transport: [shared_memory, udp_loopback]\n"));
  ASSERT_EQ(e.cells.size(), 8u);
  EXPECT_EQ(e.cells[0].id,
            "c001-scenario=centralized-profile=shm_best_effort-transport=shared_memory");
  EXPECT_EQ(e.cells[1].id,
            "c002-scenario=centralized-profile=shm_best_effort-transport=udp_loopback");
  EXPECT_EQ(e.cells[2].id,
            "c003-scenario=centralized-profile=udp_loopback-transport=shared_memory");
  EXPECT_EQ(e.cells[7].id,
            "c008-scenario=decentralized-profile=udp_loopback-transport=udp_loopback");
  EXPECT_EQ(e.cells[3].scenario_file, normal(kCentralized));
  EXPECT_EQ(e.cells[4].scenario_file, normal(kDecentralized));
  EXPECT_EQ(e.cells[4].profile, "shm_best_effort");
  EXPECT_EQ(e.cells[5].conditions.transport, "udp_loopback");
  EXPECT_EQ(e.cells[6].varied, (Pairs{{"scenario", "decentralized"},
                                      {"profile", "udp_loopback"},
                                      {"transport", "shared_memory"}}));
}

TEST(ExperimentFile, IdsKeepOnlyFolderSafeCharactersButVariedKeepsTheText) {
  const Experiment e =
      loadExperiment(writeExperiment(required() + "matrix:\n  deadline_ms: [\"1e+2\", 2.5]\n"));
  ASSERT_EQ(e.cells.size(), 2u);
  EXPECT_EQ(e.cells[0].id, "c001-deadline_ms=1e_2");
  EXPECT_EQ(e.cells[0].varied, (Pairs{{"deadline_ms", "1e+2"}}));
  EXPECT_EQ(e.cells[0].conditions.deadline_ms, 100.0);
  EXPECT_EQ(e.cells[1].id, "c002-deadline_ms=2.5");
}

TEST(ExperimentFile, DefaultsGiveOneCellOnTheDefaultProfileSet) {
  const Experiment e = loadExperiment(writeExperiment(required() + "profiles_file: \"\"\n"));
  EXPECT_EQ(e.repeats, 1);
  EXPECT_EQ(e.description, "");
  EXPECT_EQ(e.profiles, std::vector<std::string>{"shm_best_effort"});
  EXPECT_EQ(e.profiles_file, "");
  EXPECT_TRUE(e.variants.empty());
  ASSERT_EQ(e.cells.size(), 1u);
  const ExperimentCell& c = e.cells[0];
  EXPECT_EQ(c.id, "c001");
  EXPECT_EQ(c.profile, "shm_best_effort");
  EXPECT_TRUE(c.varied.empty());
  EXPECT_TRUE(c.overrides.empty());
  EXPECT_EQ(c.conditions.mode, "realtime");
  EXPECT_EQ(c.conditions.transport, "");
  EXPECT_EQ(c.conditions.reliability, "");
  EXPECT_EQ(c.conditions.history_depth, 0);
  EXPECT_EQ(c.conditions.loss_percent, 0);
  EXPECT_EQ(c.conditions.variant, "");
}

TEST(ExperimentFile, PathsResolveFromTheFilesFolder) {
  const std::string dir = testDir();
  writeFile(dir + "/scenarios/s.yaml", "name: s\n");
  writeFile(dir + "/profiles/p.xml", "<profiles/>\n");
  const std::string path = writeFile(dir + "/experiments/exp.yaml",
                                     "name: rel\nduration_s: 1\nscenarios: [../scenarios/s.yaml]\n"
                                     "profiles_file: ../profiles/p.xml\n");
  const Experiment e = loadExperiment(path);
  EXPECT_EQ(e.scenarios, std::vector<std::string>{normal(dir + "/scenarios/s.yaml")});
  EXPECT_EQ(e.profiles_file, normal(dir + "/profiles/p.xml"));
  ASSERT_EQ(e.cells.size(), 1u);
  EXPECT_EQ(e.cells[0].scenario_file, normal(dir + "/scenarios/s.yaml"));
}

TEST(ExperimentFile, LossOnAProfileSetNamedUdpAndLockstepLossAreFine) {
  const Experiment e =
      loadExperiment(writeExperiment(required() + "profiles: [udp_reliable]\n"
                                                  "fixed:\n  mode: lockstep\n  load: disk\n"
                                                  "matrix:\n  loss_percent: [0, 20]\n"));
  ASSERT_EQ(e.cells.size(), 2u);
  EXPECT_EQ(e.cells[1].conditions.loss_percent, 20);
  EXPECT_EQ(e.cells[1].conditions.mode, "lockstep");
}

TEST(ExperimentFileErrors, MissingName) {
  expectError("duration_s: 5\nscenarios: [\"" + kCentralized + "\"]\n", "name",
              "missing (required)", "");
}

TEST(ExperimentFileErrors, NameWithCharactersOutsideTheSet) {
  expectError("name: Loss!\nduration_s: 5\nscenarios: [\"" + kCentralized + "\"]\n", "name",
              "must be a name matching [a-z0-9_-]+", "Loss!");
}

TEST(ExperimentFileErrors, DurationNotPositive) {
  expectError("name: t\nduration_s: 0\nscenarios: [\"" + kCentralized + "\"]\n", "duration_s",
              "must be above 0 s", "0");
  expectError("name: t\nduration_s: -2.5\nscenarios: [\"" + kCentralized + "\"]\n", "duration_s",
              "must be above 0 s", "-2.5");
}

TEST(ExperimentFileErrors, RepeatsZero) {
  expectError(required() + "repeats: 0\n", "repeats", "must be in [1, 100]", "0");
}

TEST(ExperimentFileErrors, MissingScenarioFileNamesTheIndexAndTheResolvedPath) {
  const std::string resolved = normal(testDir() + "/nope.yaml");
  expectError("name: t\nduration_s: 5\nscenarios: [\"" + kCentralized + "\", nope.yaml]\n",
              "scenarios.1", "no such file: " + resolved, "nope.yaml");
}

TEST(ExperimentFileErrors, EmptyScenarioList) {
  expectError("name: t\nduration_s: 5\nscenarios: []\n", "scenarios",
              "must be a non-empty list of scenario files", "[]");
}

TEST(ExperimentFileErrors, MissingProfilesFile) {
  const std::string resolved = normal(testDir() + "/profiles/coop.xml");
  expectError(required() + "profiles_file: profiles/../profiles/coop.xml\n", "profiles_file",
              "no such file: " + resolved, "profiles/../profiles/coop.xml");
}

TEST(ExperimentFileErrors, DuplicateOrBadProfileNames) {
  expectError(required() + "profiles: [udp_loopback, reliable, udp_loopback]\n", "profiles.2",
              "is listed twice (also profiles.0)", "udp_loopback");
  expectError(required() + "profiles: [udp-loopback]\n", "profiles.0",
              "must be a name matching [A-Za-z0-9_]+", "udp-loopback");
}

TEST(ExperimentFileErrors, UnknownTopLevelKey) {
  expectError(required() + "colour: red\n", "colour", "unknown key (expected one of: name,", "");
}

TEST(ExperimentFileErrors, UnknownConditionKey) {
  expectError(required() + "matrix:\n  los_percent: [1]\n", "matrix.los_percent",
              "unknown condition key (known: mode, transport,", "");
  expectError(required() + "fixed:\n  colour: red\n", "fixed.colour",
              "unknown condition key (known: mode, transport,", "");
}

TEST(ExperimentFileErrors, MatrixValueNotAList) {
  expectError(required() + "matrix:\n  loss_percent: 5\n", "matrix.loss_percent",
              "must be a non-empty list of values", "5");
}

TEST(ExperimentFileErrors, MatrixEmptyList) {
  expectError(required() + "matrix:\n  history_depth: []\n", "matrix.history_depth",
              "must be a non-empty list of values", "[]");
}

TEST(ExperimentFileErrors, FixedValueIsAList) {
  expectError(required() + "fixed:\n  history_depth: [1, 2]\n", "fixed.history_depth",
              "must be one value", "[1, 2]");
}

TEST(ExperimentFileErrors, LossOutOfRange) {
  expectError(required() + "profiles: [udp_loopback]\nmatrix:\n  loss_percent: [0, 5, 120]\n",
              "matrix.loss_percent.2", "must be in [0, 100] %", "120");
}

TEST(ExperimentFileErrors, NonIntegerHistoryDepth) {
  expectError(required() + "fixed:\n  history_depth: 2.5\n", "fixed.history_depth",
              "expected a whole number", "2.5");
}

TEST(ExperimentFileErrors, ValuesOutOfRangeOrNotInTheList) {
  expectError(required() + "fixed:\n  mode: paused\n", "fixed.mode",
              "must be one of: lockstep, realtime", "paused");
  expectError(required() + "matrix:\n  sensor_rate_hz: [100, 200000]\n", "matrix.sensor_rate_hz.1",
              "must be in (0, 100000] Hz", "200000");
  expectError(required() + "fixed:\n  delay_mean_s: 11\n", "fixed.delay_mean_s",
              "must be in [0, 10] s", "11");
  expectError(required() + "fixed:\n  load: busy\n", "fixed.load",
              "must be one of: idle, cpu, disk", "busy");
  expectError(required() + "matrix:\n  control_rate_hz: [1000, 0]\n", "matrix.control_rate_hz.1",
              "must be in (0, 100000] Hz", "0");
  // The command line's and the middleware's bound: an hour.
  expectError(required() + "fixed:\n  deadline_ms: 3600001\n", "fixed.deadline_ms",
              "must be in (0, 3.6e+06] ms", "3600001");
}

// Each QoS condition is checked by its row (dds::qosParameterRows), as the command line checks
// the same override: a value past the row's bound, or outside its words, is refused by key.
TEST(ExperimentFileErrors, EveryQosConditionIsCheckedByItsRow) {
  for (const dds::QosParameterRow& row : dds::qosParameterRows()) {
    const std::string key = row.key;
    const bool word = row.rule.kind == parameter::Kind::kWord;
    const std::string value =
        word ? "nonsense" : std::to_string(static_cast<long long>(2 * row.rule.range.max + 1));
    const std::string problem = "must be " + row.rule.mustBe();
    // loss_percent needs a UDP profile set to mean anything; the range is checked first.
    expectError(required() + "profiles: [udp_loopback]\nfixed:\n  " + key + ": " + value + "\n",
                "fixed." + key, problem, value);
  }
}

std::string withoutBackticks(std::string text) {
  text.erase(std::remove(text.begin(), text.end(), '`'), text.end());
  return text;
}

// docs/experiments.md's table of conditions names every key the files accept, and no other, and
// each row's values begin with what its rule accepts ("(0, 3.6e+06] ms", "best_effort, reliable").
TEST(ExperimentFile, TheDocumentedConditionsAreTheAcceptedOnes) {
  std::ifstream in(std::string(COOP_SOURCE_DIR) + "/docs/experiments.md");
  std::string line;
  std::map<std::string, std::string> documented;  // key -> its values column
  bool in_table = false;
  while (std::getline(in, line)) {
    if (line.rfind("| key | values |", 0) == 0) {
      in_table = true;
      continue;
    }
    if (in_table && line.rfind("|", 0) != 0) {
      break;
    }
    // "| `history_depth` | whole numbers in [1, 10000] | ...": one key per row.
    if (in_table && line.rfind("| `", 0) == 0) {
      const std::size_t values_at = line.find(" | ") + 3;
      const std::string key = withoutBackticks(line.substr(2, values_at - 5));
      documented[key] =
          withoutBackticks(line.substr(values_at, line.find(" | ", values_at) - values_at));
    }
  }
  std::vector<std::string> accepted;
  for (const ExperimentConditionRow& row : experimentConditionRows()) {
    accepted.push_back(row.key);
    const auto at = documented.find(row.key);
    ASSERT_NE(at, documented.end()) << row.key << " is not in docs/experiments.md";
    EXPECT_EQ(at->second.rfind(row.allowed, 0), 0u)
        << row.key << ": the docs say \"" << at->second << "\", its rule accepts " << row.allowed;
  }
  std::vector<std::string> keys;
  for (const auto& entry : documented) {
    keys.push_back(entry.first);
  }
  std::sort(accepted.begin(), accepted.end());
  EXPECT_EQ(keys, accepted);
}

TEST(ExperimentFile, TargetsAreLimitsPerLoadOnTheReportsMetrics) {
  const Experiment e = loadExperiment(
      writeExperiment(required() +
                      "cyclictest: true\n"
                      "targets:\n"
                      "  idle: {safe_torque_percent_max: 0.1, commands_in_period_percent_min: 99}\n"
                      "  cpu: &loaded {object_rms_ratio_max: 1.1}\n"
                      "  disk: *loaded\n"));
  EXPECT_TRUE(e.cyclictest);
  ASSERT_EQ(e.targets.size(), 4u);
  EXPECT_EQ(e.targets[0].load, "idle");
  EXPECT_EQ(e.targets[0].metric, "safe_torque_percent");
  EXPECT_TRUE(e.targets[0].is_max);
  EXPECT_EQ(e.targets[0].limit, 0.1);
  EXPECT_EQ(e.targets[1].metric, "commands_in_period_percent");
  EXPECT_FALSE(e.targets[1].is_max);
  EXPECT_EQ(e.targets[1].limit, 99.0);
  EXPECT_EQ(e.targets[3].load, "disk");
  EXPECT_EQ(e.targets[3].metric, "object_rms_ratio");
  EXPECT_EQ(e.targets[3].limit, 1.1);
}

TEST(ExperimentFileErrors, TargetsNameALoadAMetricAndADirection) {
  expectError(required() + "targets:\n  busy: {safe_torque_percent_max: 1}\n", "targets.busy",
              "targets are given per load (idle, cpu, disk)", "busy");
  expectError(required() + "targets:\n  idle: {safe_torque_percent: 1}\n",
              "targets.idle.safe_torque_percent", "a target is a metric with _max or _min",
              "safe_torque_percent");
  expectError(required() + "targets:\n  idle: {torque_max: 1}\n", "targets.idle.torque_max",
              "(metrics: safe_torque_percent, commands_in_period_percent", "torque_max");
  expectError(required() + "targets:\n  idle: {safe_torque_percent_max: [1]}\n",
              "targets.idle.safe_torque_percent_max", "must be", "[1]");
  expectError(required() + "cyclictest: yes\n", "cyclictest", "must be one of: true, false", "yes");
}

TEST(ExperimentFile, OverridesEditTheFileBeforeItIsRead) {
  const Experiment e = loadExperiment(
      writeExperiment(required() + "repeats: 3\nmatrix:\n  load: [idle, cpu, disk]\n"),
      {"repeats=1", "matrix.load=[disk]"});
  EXPECT_EQ(e.repeats, 1);
  ASSERT_EQ(e.cells.size(), 1u);
  EXPECT_EQ(e.cells[0].conditions.load, "disk");
  EXPECT_EQ(e.overrides, (std::vector<std::string>{"repeats=1", "matrix.load=[disk]"}));
  try {
    loadExperiment(writeExperiment(required()), {"repeat=1"});
    ADD_FAILURE() << "a key the file lacks was accepted";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("repeat=1"), std::string::npos) << error.what();
  }
}

// docs/experiments.md's table of target metrics is the loader's table (targetMetricRows), in its
// order; tests/scripts/test_experiment_realtime.py checks that the report computes each one.
TEST(ExperimentFile, TheDocumentedTargetMetricsAreTheAcceptedOnes) {
  std::ifstream in(std::string(COOP_SOURCE_DIR) + "/docs/experiments.md");
  std::vector<std::string> documented;
  bool in_table = false;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| target metric |", 0) == 0) {
      in_table = true;
    } else if (in_table && line.rfind("| `", 0) == 0) {
      documented.push_back(withoutBackticks(line.substr(2, line.find(" | ", 2) - 2)));
    } else if (in_table && line.rfind("|", 0) != 0) {
      break;
    }
  }
  std::vector<std::string> accepted;
  for (const TargetMetricRow& row : targetMetricRows()) {
    accepted.emplace_back(row.name);
  }
  EXPECT_EQ(documented, accepted);
}

// Every file of experiments/ loads, and the real-time bench judges every load it runs.
TEST(ExperimentFile, TheShippedExperimentsLoadAndTheBenchJudgesEachOfItsLoads) {
  std::size_t files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(COOP_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() == ".yaml") {
      ++files;
      EXPECT_NO_THROW(loadExperiment(entry.path().string())) << entry.path();
    }
  }
  EXPECT_GE(files, 5u);
  const Experiment bench =
      loadExperiment(std::string(COOP_SOURCE_DIR) + "/experiments/realtime.yaml");
  EXPECT_TRUE(bench.cyclictest);
  for (const ExperimentCell& cell : bench.cells) {
    bool judged = false;
    for (const Target& t : bench.targets) {
      judged = judged || t.load == cell.conditions.load;
    }
    EXPECT_TRUE(judged) << cell.id << ": no target for load " << cell.conditions.load;
  }
}

TEST(ExperimentFileErrors, RepeatedMatrixValue) {
  expectError(required() + "matrix:\n  history_depth: [1, 4, 1]\n", "matrix.history_depth.2",
              "repeats matrix.history_depth.0", "1");
}

TEST(ExperimentFileErrors, KeyInBothFixedAndMatrix) {
  expectError(required() +
                  "profiles: [udp_loopback]\nfixed:\n  loss_percent: 0\n"
                  "matrix:\n  loss_percent: [0, 5]\n",
              "fixed.loss_percent", "is also varied under matrix.loss_percent ([0, 5])", "0");
}

TEST(ExperimentFileErrors, UnknownVariant) {
  expectError(required() +
                  "variants:\n  damping_x2: [\"admittance.damping=[1, 1, 1, 1, 1, 1]\"]\n"
                  "matrix:\n  variant: [damping_x2, stiff]\n",
              "matrix.variant.1", "is not defined under variants (defined: damping_x2)", "stiff");
  expectError(required() + "fixed:\n  variant: stiff\n", "fixed.variant",
              "is not defined under variants (none are defined)", "stiff");
}

TEST(ExperimentFileErrors, VariantOverrideWithoutKey) {
  expectError(required() + "variants:\n  stiff: [\"=5\"]\n", "variants.stiff.0",
              "must be an override \"dotted.key=value\" with a non-empty key", "=5");
  expectError(required() + "variants:\n  Stiff: []\n", "variants.Stiff",
              "a variant name must match [a-z0-9_-]+", "Stiff");
}

TEST(ExperimentFileErrors, AmplitudeAboveTheCellsMean) {
  expectError(required() + "matrix:\n  delay_mean_s: [0.1]\n  delay_amplitude_s: [0.05, 0.2]\n",
              "matrix.delay_amplitude_s.1",
              "must not exceed delay_mean_s (0.1) in cell c002 (delay_mean_s=0.1, "
              "delay_amplitude_s=0.2)",
              "0.2");
  expectError(required() + "fixed:\n  delay_amplitude_s: 0.01\n", "fixed.delay_amplitude_s",
              "must not exceed delay_mean_s (0, the default) in cell c001", "0.01");
}

TEST(ExperimentFileErrors, LossWithoutUdp) {
  expectError(required() + "matrix:\n  loss_percent: [0, 5]\n", "matrix.loss_percent.1",
              "the cell has the profile set's transport and profile set shm_best_effort in cell "
              "c002 (loss_percent=5)",
              "5");
  // A UDP profile set does not help when the cell names another transport.
  expectError(required() +
                  "profiles: [udp_loopback]\nfixed:\n  transport: shared_memory\n"
                  "  loss_percent: 10\n",
              "fixed.loss_percent", "the cell has transport shared_memory", "10");
}

TEST(ExperimentFileErrors, LockstepWithDelayOrSensorRate) {
  expectError(required() + "fixed:\n  mode: lockstep\nmatrix:\n  delay_mean_s: [0, 0.1]\n",
              "matrix.delay_mean_s.1",
              "applies to realtime cells only, and mode is lockstep in cell c002 "
              "(delay_mean_s=0.1)",
              "0.1");
  expectError(required() + "fixed:\n  sensor_rate_hz: 100\nmatrix:\n  mode: [realtime, lockstep]\n",
              "fixed.sensor_rate_hz",
              "applies to realtime cells only, and mode is lockstep in cell c002 (mode=lockstep)",
              "100");
}

}  // namespace
}  // namespace coop::runtime
