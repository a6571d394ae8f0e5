// ChildProcess, the one way the programs start others: exit codes as a shell reports them,
// start failures as errors naming the program, arguments passed without a shell, and no child
// left running once its handle is gone.

#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "coop/runtime/child_process.hpp"

namespace coop::runtime {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string outputPath(const char* name) {
  return std::string(COOP_TEST_TMP_DIR) + "/child_process_" + name + ".txt";
}

TEST(ChildProcess, ReportsTheExitStatusAsAShellDoes) {
  EXPECT_EQ(runToEnd({"/bin/sh", "-c", "exit 3"}), 3);
  EXPECT_EQ(runToEnd({"true"}), 0) << "a name without '/' is looked up on PATH";
  ChildProcess killed({"sleep", "30"});
  killed.signal(SIGKILL);
  ASSERT_TRUE(killed.waitFor(10.0));
  EXPECT_EQ(killed.exitCode(), 128 + SIGKILL);
  EXPECT_TRUE(killed.killedBy(SIGKILL));
  EXPECT_EQ(killed.describeEnd(), "was killed by signal Killed");
}

TEST(ChildProcess, AProgramThatCannotStartIsAnErrorNamingIt) {
  try {
    ChildProcess missing({"/nonexistent/coop_program", "--help"});
    FAIL() << "started a program that does not exist";
  } catch (const SpawnError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot start /nonexistent/coop_program: " + std::string(std::strerror(ENOENT)));
  }
  EXPECT_THROW(ChildProcess({"true"}, ChildOptions{"/nonexistent/folder/out.txt"}),
               std::runtime_error);
}

TEST(ChildProcess, ArgumentsReachTheProgramAsTheyAreWithoutAShell) {
  const std::string out = outputPath("arguments");
  const std::string tricky = "it's a \"folder\" with $(spaces) and ; `quotes`";
  ASSERT_EQ(runToEnd({"printf", "%s", tricky}, ChildOptions{out}), 0);
  EXPECT_EQ(readText(out), tricky);
}

TEST(ChildProcess, StderrGoesToTheOutputOnlyWhenAsked) {
  const std::string both = outputPath("both");
  const std::string only_stdout = outputPath("stdout");
  const std::vector<std::string> argv{"/bin/sh", "-c", "echo out; echo err >&2"};
  ASSERT_EQ(runToEnd(argv, ChildOptions{both, true}), 0);
  testing::internal::CaptureStderr();
  ASSERT_EQ(runToEnd(argv, ChildOptions{only_stdout, false}), 0);
  testing::internal::GetCapturedStderr();
  EXPECT_EQ(readText(both), "out\nerr\n");
  EXPECT_EQ(readText(only_stdout), "out\n");
}

TEST(ChildProcess, NoChildOutlivesItsHandle) {
  pid_t pid = -1;
  {
    ChildProcess sleeper({"sleep", "30"});
    pid = sleeper.pid();
    ASSERT_FALSE(sleeper.ended());
    ChildProcess moved = std::move(sleeper);
    EXPECT_EQ(moved.pid(), pid);
    EXPECT_TRUE(sleeper.ended()) << "a moved-from handle holds nothing";
  }
  // Reaped: the pid names no process of ours any more.
  EXPECT_NE(kill(pid, 0), 0);
  EXPECT_EQ(errno, ESRCH);
}

}  // namespace
}  // namespace coop::runtime
