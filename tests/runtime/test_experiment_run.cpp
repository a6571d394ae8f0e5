// `coop experiment` as a user runs it: an experiment file in, run folders and a report out;
// a second run resumes; loss really drops messages; bad files fail at once; --dry-run runs
// nothing; Ctrl-C leaves nothing running and nothing marked done.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "coop/runtime/child_process.hpp"

namespace coop {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using runtime::ChildOptions;
using runtime::ChildProcess;

const std::string kScenario = std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml";
// Far beyond any run here: only a hung child reaches it.
constexpr double kChildTimeoutS = 180.0;

// A folder per test, emptied first, so a rerun of the test starts from nothing.
std::string testDir() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(COOP_TEST_TMP_DIR) / "experiment_run" /
                       (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string writeExperiment(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/experiment.yaml";
  std::ofstream(path) << text;
  return path;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path << " is missing";
  return in ? nlohmann::json::parse(in) : nlohmann::json();
}

// Polls `condition` every 20 ms for at most `timeout_s`.
bool waitFor(const std::function<bool()>& condition, double timeout_s) {
  const Clock::time_point until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                     std::chrono::duration<double>(timeout_s));
  while (!condition()) {
    if (Clock::now() > until) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

// The number a shell command prints (pgrep -c), 0 when it prints none.
int countOf(const std::string& command) {
  FILE* pipe = popen(command.c_str(), "r");
  int n = 0;
  if (pipe != nullptr) {
    if (std::fscanf(pipe, "%d", &n) != 1) {
      n = 0;
    }
    pclose(pipe);
  }
  return n;
}

// `coop <args>` with stdout and stderr into `log`, started but not waited for; killed should
// this test die.
ChildProcess startCoop(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> argv{COOP_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return ChildProcess(argv, ChildOptions{log, true, SIGKILL});
}

struct Outcome {
  int exit_code = -1;
  std::string output;
  double wall_s = 0.0;
};

Outcome finish(ChildProcess& coop, const std::string& log, Clock::time_point start) {
  const double left_s =
      kChildTimeoutS - std::chrono::duration<double>(Clock::now() - start).count();
  if (!coop.waitFor(left_s)) {
    coop.signal(SIGKILL);
    coop.wait();
  }
  Outcome o;
  o.exit_code = coop.exitCode();
  o.output = readText(log);
  o.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  return o;
}

// Runs `coop experiment <file> <args>`; each call its own log, kept beside the experiment.
Outcome experiment(const std::string& file, const std::vector<std::string>& args) {
  static int call = 0;
  const std::string log =
      fs::path(file).parent_path().string() + "/coop_" + std::to_string(++call) + ".log";
  std::vector<std::string> all{"experiment", file};
  all.insert(all.end(), args.begin(), args.end());
  const Clock::time_point start = Clock::now();
  ChildProcess coop = startCoop(all, log);
  return finish(coop, log, start);
}

std::size_t countOf(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

bool nearlyEqual(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

const char* const kTwoTransports =
    "name: two-transports\n"
    "duration_s: 2\n"
    "scenarios: [\"%SCENARIO%\"]\n"
    "matrix:\n"
    "  transport: [shared_memory, udp_loopback]\n";

std::string withScenario(std::string text) {
  const std::string marker = "%SCENARIO%";
  text.replace(text.find(marker), marker.size(), kScenario);
  return text;
}

TEST(Experiment, TwoCellsRunEndToEndIntoTheReport) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir, withScenario(kTwoTransports));
  const std::string out = dir + "/results";
  const Outcome o = experiment(file, {"--out", out, "--domain", "150"});
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("report: " + out + "/report.md"), std::string::npos) << o.output;
  EXPECT_TRUE(fs::exists(out + "/experiment.yaml"));
  EXPECT_EQ(readText(out + "/experiment.yaml"), readText(file));
  EXPECT_TRUE(fs::exists(out + "/baselines/centralized/summary.json"));
  EXPECT_TRUE(fs::exists(out + "/report.md"));

  const nlohmann::json plan = readJson(out + "/experiment.json");
  const nlohmann::json report = readJson(out + "/report.json");
  ASSERT_EQ(plan["cells"].size(), 2u);
  ASSERT_EQ(report["cells"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string id = plan["cells"][i]["id"];
    const std::string run = out + "/cells/" + id + "/rep1";
    const nlohmann::json summary = readJson(run + "/summary.json");
    const nlohmann::json run_info = readJson(run + "/run.json");
    EXPECT_EQ(run_info["exit_code"], 0) << id;
    EXPECT_EQ(plan["cells"][i]["scenario_name"], "centralized");
    const nlohmann::json& cell = report["cells"][i];
    EXPECT_EQ(cell["id"], id);
    EXPECT_EQ(cell["repeats_ok"], 1) << id;
    const double rms_mm = cell["metrics"]["object_rms_mm"]["median"];
    EXPECT_TRUE(
        nearlyEqual(rms_mm, 1e3 * summary["object"]["object_rms_vs_desired_m"].get<double>()))
        << id << ": report " << rms_mm << " mm";
    const double p99_us = cell["metrics"]["topic.state.p99_us"]["median"];
    EXPECT_TRUE(nearlyEqual(p99_us, summary["middleware"]["topics"]["state"]["one_way_us"]["p99"]))
        << id;
  }
  EXPECT_EQ(plan["cells"][0]["conditions"]["transport"], "shared_memory");
  EXPECT_EQ(plan["cells"][1]["conditions"]["transport"], "udp_loopback");
  const nlohmann::json baseline = readJson(out + "/baselines/centralized/summary.json");
  EXPECT_TRUE(nearlyEqual(report["baselines"]["centralized"]["object_rms_mm"],
                          1e3 * baseline["object"]["object_rms_vs_desired_m"].get<double>()));
}

TEST(Experiment, ASecondRunSkipsWhatIsDoneAndRerunsWhatIsNot) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: resume\n"
                                           "duration_s: 1\n"
                                           "repeats: 2\n"
                                           "scenarios: [\"" +
                                               kScenario + "\"]\n");
  const std::string out = dir + "/results";
  const std::vector<std::string> args{"--out", out, "--domain", "151", "--no-report"};
  const Outcome first = experiment(file, args);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string rep1 = out + "/cells/c001/rep1/run.json";
  const std::string rep2 = out + "/cells/c001/rep2/run.json";
  const fs::file_time_type rep1_written = fs::last_write_time(rep1);
  const fs::file_time_type rep2_written = fs::last_write_time(rep2);

  const Outcome again = experiment(file, args);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("2 of 2 runs and 1 of 1 baselines done already"), std::string::npos)
      << again.output;
  EXPECT_EQ(countOf(again.output, "... ok "), 0u) << again.output;
  EXPECT_LT(again.wall_s, 2.0) << "nothing should have run:\n" << again.output;
  EXPECT_EQ(fs::last_write_time(rep1), rep1_written);
  EXPECT_EQ(fs::last_write_time(rep2), rep2_written);

  fs::remove(rep2);
  const Outcome rerun = experiment(file, args);
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("1 of 2 runs and 1 of 1 baselines done already"), std::string::npos)
      << rerun.output;
  EXPECT_NE(rerun.output.find("run 2 of 2 (c001, repeat 2 of 2)"), std::string::npos)
      << rerun.output;
  EXPECT_EQ(countOf(rerun.output, "... ok "), 1u) << rerun.output;
  EXPECT_EQ(fs::last_write_time(rep1), rep1_written);
  EXPECT_TRUE(fs::exists(rep2));
  EXPECT_TRUE(fs::exists(out + "/cells/c001/rep2/summary.json"));
}

TEST(Experiment, TheLossConditionDropsThatShareOfMessages) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: loss\n"
                                           "duration_s: 2\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "profiles: [udp_loopback]\n"
                                               "fixed:\n"
                                               "  loss_percent: 20\n");
  const std::string out = dir + "/results";
  const Outcome o = experiment(file, {"--out", out, "--domain", "152", "--no-report"});
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const nlohmann::json summary = readJson(out + "/cells/c001/rep1/summary.json");
  // The state topic carries a sample per control step to every agent: enough for a share.
  const nlohmann::json& state = summary["middleware"]["topics"]["state"];
  const double lost = state["samples_lost"];
  const double received = state["one_way_us"]["count"];
  ASSERT_GT(received, 1000.0);
  const double share = lost / (lost + received);
  EXPECT_GT(share, 0.10) << lost << " lost, " << received << " received";
  EXPECT_LT(share, 0.30) << lost << " lost, " << received << " received";
}

TEST(Experiment, AMalformedFileExitsTwoNamingTheFileAndTheKey) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: bad\n"
                                           "duration_s: 2\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "matrix:\n"
                                               "  history_depth: [1, 0]\n");
  const Outcome o = experiment(file, {"--out", dir + "/results", "--domain", "153"});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("coop: error: " + file + ": matrix.history_depth.1: "), std::string::npos)
      << o.output;
  EXPECT_FALSE(fs::exists(dir + "/results"));
}

TEST(Experiment, ABadCellFailsBeforeTheFirstRunWithTheScenarioLoadersMessage) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: bad-cell\n"
                                           "duration_s: 2\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "variants:\n"
                                               "  fine: []\n"
                                               "  broken: [plant.no_such_key=1]\n"
                                               "matrix:\n"
                                               "  variant: [fine, broken]\n");
  const Outcome o = experiment(file, {"--out", dir + "/results", "--domain", "153"});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("coop: error: " + kScenario + ": "), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("no_such_key"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("c002-variant=broken"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir + "/results")) << "the fine cell ran first";
}

// A lockstep cell over a set whose history is too short for lockstep is refused up front, as
// `coop launch` would refuse it at its start.
TEST(Experiment, ALockstepCellOverAShallowHistoryFailsBeforeTheFirstRun) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: shallow\n"
                                           "duration_s: 2\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "profiles: [shm_best_effort]\n"
                                               "matrix:\n"
                                               "  mode: [realtime, lockstep]\n");
  const Outcome o = experiment(file, {"--out", dir + "/results", "--domain", "154"});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("profile 'shm_best_effort' keeps a history of 1"), std::string::npos)
      << o.output;
  EXPECT_NE(o.output.find("c002-mode=lockstep"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(dir + "/results")) << "the real-time cell ran first";
}

TEST(Experiment, ADryRunPrintsOneCommandPerRunAndRunsNothing) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: dry\n"
                                           "duration_s: 0.5\n"
                                           "repeats: 2\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "profiles: [udp_loopback]\n"
                                               "matrix:\n"
                                               "  loss_percent: [0, 10]\n"
                                               "  delay_mean_s: [0.1]\n");
  const std::string out = dir + "/results";
  const Outcome o = experiment(file, {"--out", out, "--domain", "154", "--dry-run"});
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(countOf(o.output, COOP_BINARY + std::string(" launch ")), 4u) << o.output;
  EXPECT_EQ(countOf(o.output, COOP_BINARY + std::string(" run ")), 1u) << o.output;
  EXPECT_EQ(countOf(o.output, "--drop-percent 10 "), 2u) << o.output;
  EXPECT_EQ(countOf(o.output, "--set realtime.injected_delay.mean_s=0.1 "), 4u) << o.output;
  EXPECT_NE(o.output.find("--out " + out + "/cells/c002-loss_percent=10-delay_mean_s=0.1/rep2"),
            std::string::npos)
      << o.output;
  EXPECT_FALSE(fs::exists(out));
}

// The positions of `what` in `text`, in order.
std::vector<std::size_t> positionsOf(const std::string& text,
                                     const std::vector<std::string>& what) {
  std::vector<std::size_t> at;
  for (const std::string& w : what) {
    at.push_back(text.find(w));
    EXPECT_NE(at.back(), std::string::npos) << w << " is not in:\n" << text;
  }
  return at;
}

// Another build, as a user points at one: its own folder with coop and the programs beside it.
std::string linkedBuild(const std::string& dir) {
  const fs::path build = fs::path(dir) / "other_build";
  fs::create_directories(build);
  const fs::path programs = fs::path(COOP_BINARY).parent_path();
  for (const char* program : {"coop", "coop_simulator", "coop_agent", "coop_recorder"}) {
    fs::create_symlink(programs / program, build / program);
  }
  return (build / "coop").string();
}

TEST(Experiment, WithABaselineEachCellRunsOnBothBuildsBackToBackRepeatAfterRepeat) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: builds\n"
                                           "duration_s: 0.5\n"
                                           "repeats: 3\n"
                                           "cyclictest: true\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "matrix:\n"
                                               "  control_rate_hz: [2000]\n"
                                               "  load: [idle, cpu]\n");
  const std::string baseline = linkedBuild(dir);
  const std::string out = dir + "/results";
  const Outcome o =
      experiment(file, {"--out", out, "--dry-run", "--baseline", baseline, "--set", "repeats=2"});
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(countOf(o.output, COOP_BINARY + std::string(" launch ")), 4u) << o.output;
  EXPECT_EQ(countOf(o.output, baseline + " launch "), 4u) << o.output;
  const std::string cells = "--out " + out + "/cells/";
  const std::string idle = "c001-control_rate_hz=2000-load=idle";
  const std::string cpu = "c002-control_rate_hz=2000-load=cpu";
  const std::vector<std::size_t> at =
      positionsOf(o.output, {baseline + " run " + kScenario, cells + idle + "/rep1",
                             cells + idle + "-build=baseline/rep1", cells + cpu + "/rep1",
                             cells + cpu + "-build=baseline/rep1", cells + idle + "/rep2",
                             cells + cpu + "-build=baseline/rep2"});
  EXPECT_TRUE(std::is_sorted(at.begin(), at.end())) << o.output;
  // Each build's lockstep reference at the cell's rate; the floor at the simulator's priority
  // and the cell's period; the load beside its cells only.
  EXPECT_NE(o.output.find("--set timing.control_rate_hz=2000 --out " + out +
                          "/baselines/centralized-2000hz-build=baseline --quiet"),
            std::string::npos)
      << o.output;
  EXPECT_EQ(countOf(o.output, "beside: cyclictest -m -q --policy=fifo -p 80 -i 500 "), 8u)
      << o.output;
  EXPECT_EQ(countOf(o.output, "beside: stress-ng --cpu 0 "), 4u) << o.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Experiment, ABaselineWithoutItsNodeProgramsIsRefusedByName) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir, withScenario(kTwoTransports));
  const std::string lone = dir + "/lone/coop";
  fs::create_directories(dir + "/lone");
  fs::create_symlink(COOP_BINARY, lone);
  const Outcome o = experiment(file, {"--dry-run", "--baseline", lone});
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_NE(o.output.find("--baseline: " + dir + "/lone/coop_simulator is missing"),
            std::string::npos)
      << o.output;
}

TEST(Experiment, CtrlCStopsTheRunAndItsLoadAndMarksNothingDone) {
  const std::string dir = testDir();
  const std::string file = writeExperiment(dir,
                                           "name: interrupted\n"
                                           "duration_s: 5\n"
                                           "scenarios: [\"" +
                                               kScenario +
                                               "\"]\n"
                                               "fixed:\n"
                                               "  load: cpu\n");
  const std::string out = dir + "/results";
  const std::string log = dir + "/coop.log";
  const Clock::time_point start = Clock::now();
  ChildProcess coop =
      startCoop({"experiment", file, "--out", out, "--domain", "155", "--no-report"}, log);
  // Interrupted while the launch is under way: all five participants of its first run started.
  const std::string participants =
      "pgrep -c -f '[c]oop_(simulator|agent|recorder) .*--domain 155 '";
  ASSERT_TRUE(waitFor([&] { return countOf(participants) == 5; }, 30.0))
      << "the first run's participants never all started: " << readText(log);
  coop.signal(SIGINT);
  const Outcome o = finish(coop, log, start);
  EXPECT_EQ(o.exit_code, 130) << o.output;
  EXPECT_NE(o.output.find("interrupted; rerun the same command to resume (0 runs done)"),
            std::string::npos)
      << o.output;
  EXPECT_FALSE(fs::exists(out + "/cells/c001/rep1/run.json"));
  // init reaps the orphans within moments
  EXPECT_TRUE(waitFor([] { return std::system("pgrep -f '^stress-ng' > /dev/null") != 0; }, 10.0))
      << "stress-ng is still running";
  EXPECT_TRUE(waitFor([&] { return countOf(participants) == 0; }, 10.0))
      << "participants are still running";
}

}  // namespace
}  // namespace coop
