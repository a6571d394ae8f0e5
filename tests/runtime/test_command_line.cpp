// The programs' command-line conventions: a parse error exits 2 with "<program>: error:" and a
// pointer to --help; an unknown subcommand is named; bounds are readable; --version.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "coop/runtime/child_process.hpp"

namespace {

struct Outcome {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

// Runs a program beside coop with `args` (no shell), its stdout and stderr together.
Outcome run(const std::string& program, const std::vector<std::string>& args) {
  // ctest runs each test as a process of its own, side by side: a log per test and call.
  static int call = 0;
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string log = std::string(COOP_TEST_TMP_DIR) + "/command_line_" + test->name() + "_" +
                          std::to_string(++call) + ".log";
  std::vector<std::string> argv{
      (std::filesystem::path(COOP_BINARY).parent_path() / program).string()};
  argv.insert(argv.end(), args.begin(), args.end());
  Outcome o;
  o.exit_code = coop::runtime::runToEnd(argv, coop::runtime::ChildOptions{log, true});
  std::ifstream in(log);
  o.output.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return o;
}

const std::string kScenario = std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml";

TEST(CommandLine, AnUnknownSubcommandIsNamedWithTheKnownOnes) {
  const Outcome o = run("coop", {"bogus"});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("coop: error: 'bogus' is not a coop command"), std::string::npos)
      << o.output;
  EXPECT_NE(o.output.find("experiment"), std::string::npos) << o.output;
}

TEST(CommandLine, AParseErrorExitsTwoWithTheProgramsPrefixInEveryProgram) {
  for (const char* program : {"coop", "coop_simulator", "coop_agent", "coop_recorder"}) {
    const std::vector<std::string> args = std::string(program) == "coop"
                                              ? std::vector<std::string>{"run", "--no-such-option"}
                                              : std::vector<std::string>{"--nope"};
    const Outcome o = run(program, args);
    EXPECT_EQ(o.exit_code, 2) << program << ": " << o.output;
    EXPECT_EQ(o.output.rfind(std::string(program) + ": error: ", 0), 0u) << o.output;
    EXPECT_NE(o.output.find("--help"), std::string::npos) << o.output;
  }
}

// The option that is wrong, not the scenario that is missing because of it.
TEST(CommandLine, AnUnknownOptionIsNamedEvenWithoutTheScenario) {
  const Outcome o = run("coop", {"run", "--bogus"});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_EQ(o.output.rfind("coop: error: The following argument was not expected: --bogus", 0), 0u)
      << o.output;
}

TEST(CommandLine, ABoundIsPrintedAsWrittenNotAsAThreeHundredDigitNumber) {
  const Outcome o = run("coop", {"launch", kScenario, "--step-timeout", "-1"});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("--step-timeout: must be in (0, 3600] s, found '-1'"), std::string::npos)
      << o.output;
  EXPECT_LT(o.output.size(), 400u) << o.output;
}

// One rule per value (parameter/rule.hpp): the command line refuses a QoS override in the words an
// experiment file uses for the same key (ExperimentFileErrors.ValuesOutOfRangeOrNotInTheList).
TEST(CommandLine, AValueIsRefusedInTheWordsOfTheFiles) {
  const Outcome deadline = run("coop", {"launch", kScenario, "--deadline-ms", "3600001"});
  EXPECT_EQ(deadline.exit_code, 2) << deadline.output;
  EXPECT_NE(deadline.output.find("--deadline-ms: must be in (0, 3.6e+06] ms, found '3600001'"),
            std::string::npos)
      << deadline.output;
  const Outcome depth = run("coop", {"launch", kScenario, "--history-depth", "2.5"});
  EXPECT_NE(depth.output.find("--history-depth: expected a whole number, found '2.5'"),
            std::string::npos)
      << depth.output;
  const Outcome mode = run("coop", {"launch", kScenario, "--mode", "paused"});
  EXPECT_NE(mode.output.find("--mode: must be one of: lockstep, realtime, found 'paused'"),
            std::string::npos)
      << mode.output;
}

TEST(CommandLine, VersionAndHelpEndWell) {
  const Outcome version = run("coop", {"--version"});
  EXPECT_EQ(version.exit_code, 0) << version.output;
  EXPECT_EQ(version.output.rfind(std::string("coop ") + COOP_VERSION, 0), 0u) << version.output;
  const Outcome help = run("coop", {"launch", "--help"});
  EXPECT_EQ(help.exit_code, 0) << help.output;
  EXPECT_NE(help.output.find("--discovery-timeout"), std::string::npos);
  EXPECT_NE(help.output.find("20"), std::string::npos) << "defaults are shown";
}

// A default --help shows is one the option takes: not an unset marker outside its range, not
// the empty list of a repeatable option.
TEST(CommandLine, HelpShowsNoDefaultThatIsOnlyAnUnsetValue) {
  const Outcome agent = run("coop_agent", {"--help"});
  EXPECT_EQ(agent.exit_code, 0) << agent.output;
  EXPECT_NE(agent.output.find("--agent INT:INT in [1 - 1000] REQUIRED"), std::string::npos)
      << agent.output;
  for (const char* unset : {"=[]", "=-1", "10000]=0", "--set TEXT="}) {
    EXPECT_EQ(agent.output.find(unset), std::string::npos) << unset << " in " << agent.output;
  }
  const Outcome coop_run = run("coop", {"run", "--help"});
  EXPECT_EQ(coop_run.output.find("=[]"), std::string::npos) << coop_run.output;
}

// Each scenario's run folder gets its own figures when several run at once.
TEST(CommandLine, PlotDrawsEveryRunOfSeveralScenarios) {
  // A quote and a space in the folder: it reaches the plotting script as it is.
  const std::string out = std::string(COOP_TEST_TMP_DIR) + "/plot it's several";
  std::filesystem::remove_all(out);
  const Outcome o =
      run("coop", {"run", kScenario, std::string(COOP_SOURCE_DIR) + "/scenarios/impedance.yaml",
                   "--set", "timing.duration_s=0.2", "--quiet", "--plot", "--out", out});
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/centralized/world.png")) << o.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/impedance/world.png")) << o.output;
}

}  // namespace
