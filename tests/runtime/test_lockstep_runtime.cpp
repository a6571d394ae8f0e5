// The distributed runtime in lockstep changes no number: its run folder's time series is
// bit-identical to the in-process run's.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "../core/redundant_arm_kind.hpp"
#include "../core/test_support.hpp"
#include "../middleware/loopback_support.hpp"
#include "coop/core/run/finite_check.hpp"
#include "coop/core/run/run_scenario.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/runtime/child_process.hpp"
#include "coop/runtime/runtime.hpp"

namespace coop {
namespace {

using test::readFile;

runtime::Options lockstepOptions(const std::string& out, const std::string& profile) {
  runtime::Options o;
  o.profiles = {std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml", profile};
  dds::loadProfileSet(o.profiles);
  o.domain = dds::test::testDomain();
  o.topic_prefix = dds::test::testTopic();
  o.out_dir = out;
  return o;
}

std::string runInProcess(const Scenario& s, const std::string& base) {
  runScenario(s, base + "/in_process");
  return readFile(base + "/in_process/timeseries.csv");
}

void expectIdentical(const std::string& name, const std::vector<std::string>& overrides,
                     const std::string& profile = "reliable") {
  const Scenario s =
      loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/" + name + ".yaml", overrides);
  const std::string base = std::string(COOP_TEST_TMP_DIR) + "/" + dds::test::testTopic();
  const std::string expected = runInProcess(s, base);
  const nlohmann::json summary =
      runtime::runInOneProcess(s, lockstepOptions(base + "/dds", profile));
  const std::string actual = readFile(base + "/dds/timeseries.csv");
  ASSERT_GT(expected.size(), 10000u);
  EXPECT_EQ(actual.size(), expected.size());
  EXPECT_TRUE(actual == expected) << "the DDS run's time series differs from the in-process run";
  EXPECT_EQ(summary["mode"], "lockstep_dds");
}

TEST(LockstepRuntime, CentralizedRunIsBitIdenticalToTheInProcessRun) {
  expectIdentical("centralized", {});
}

// Arms of four joints (a test-only kind): every node, the codec and the recorder carry four
// joints per arm, and the run is still the in-process run to the bit.
TEST(LockstepRuntime, ARunOnAnotherArmKindIsBitIdenticalToTheInProcessRun) {
  const std::string base = std::string(COOP_TEST_TMP_DIR) + "/" + dds::test::testTopic();
  std::filesystem::create_directories(base);
  const Scenario s = test::centralizedOnArmKind("redundant_test", base, {"timing.duration_s=2"});
  const std::string expected = runInProcess(s, base);
  runtime::runInOneProcess(s, lockstepOptions(base + "/dds", "reliable"));
  const std::string actual = readFile(base + "/dds/timeseries.csv");
  EXPECT_NE(expected.find("a3_tau_applied_4_n_m"), std::string::npos);
  EXPECT_TRUE(actual == expected) << "the DDS run's time series differs from the in-process run";
}

// Within every range, but unstable at 1 kHz (see test_replay.cpp): over DDS the run stops at
// the step the in-process run stops at, naming it (the first node to meet the non-finite number
// says so: an agent that will not send a torque, or a node refusing the sample on the wire).
TEST(LockstepRuntime, ADivergingRunStopsAtTheStepTheInProcessRunStopsAt) {
  const Scenario s = loadScenario(
      std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml",
      {"timing.duration_s=1", "admittance.inertia=[1e-6, 1e-6, 1e-6, 1e-6, 1e-6, 1e-6]",
       "admittance.stiffness=[1e5, 1e5, 1e5, 1e5, 1e5, 1e5]",
       "external_force.pulses.0.start_s=0.1"});
  const std::string base = std::string(COOP_TEST_TMP_DIR) + "/" + dds::test::testTopic();
  auto stepOf = [](const std::string& error) {  // the digits after the first "at step "
    const std::size_t at = error.find("at step ");
    if (at == std::string::npos) {
      return std::string("(none)");
    }
    const std::size_t from = at + 8;
    return error.substr(from, error.find_first_not_of("0123456789", from) - from);
  };
  std::string in_process;
  try {
    runScenario(s, base + "/in_process");
  } catch (const NonFiniteError& e) {
    in_process = e.what();
  }
  ASSERT_NE(in_process.find("is not finite"), std::string::npos) << in_process;
  runtime::Options o = lockstepOptions(base + "/dds", "reliable");
  o.step_timeout_s = 2;  // the nodes that wait for the stopped agent give up sooner
  std::string over_dds;
  try {
    runtime::runInOneProcess(s, o);
  } catch (const std::exception& e) {
    over_dds = e.what();
  }
  EXPECT_NE(over_dds.find("not finite"), std::string::npos) << over_dds;
  EXPECT_EQ(stepOf(over_dds), stepOf(in_process)) << over_dds << "\n" << in_process;
}

TEST(LockstepRuntime, BestEffortLockstepIsBitIdenticalToo) {
  // Without acknowledgements; a lost sample would stop the run with an error, not change it.
  expectIdentical("decentralized", {"timing.duration_s=6"}, "lockstep_best_effort");
}

// The delayed chain (delay lines, the II.G and II.H estimates, the ordering of neighbour
// samples) over each way a sample can travel: intraprocess (every node a thread of this
// process), shared memory, UDP loopback and shared memory with DDS Security (a process per
// node, through `coop launch`; the security files made for the test's own topic prefix).
class LockstepTransports : public ::testing::TestWithParam<const char*> {};

const char* profileFor(const std::string& transport) {
  return transport == "udp" ? "udp_reliable" : transport == "secure" ? "secure" : "reliable";
}

TEST_P(LockstepTransports, DelayedChainIsBitIdenticalToTheInProcessRun) {
  const std::string transport = GetParam();
  const std::vector<std::string> overrides{"timing.duration_s=6"};
  const Scenario s =
      loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml", overrides);
  const std::string base = std::string(COOP_TEST_TMP_DIR) + "/" + dds::test::testTopic();
  const std::string expected = runInProcess(s, base);
  if (transport == "intraprocess") {
    runtime::runInOneProcess(s, lockstepOptions(base + "/dds", "lockstep_best_effort"));
  } else {
    std::vector<std::string> security;
    if (transport == "secure") {
      const std::vector<std::string> make{
          "bash",           std::string(COOP_SOURCE_DIR) + "/scripts/make_security.sh",
          "--agents",       "3",
          "--days",         "2",
          "--out",          base + "/security",
          "--topic-prefix", dds::test::testTopic()};
      ASSERT_EQ(runtime::runToEnd(make, {base + ".security.log", true}), 0)
          << readFile(base + ".security.log");
      security = {"--security-dir", base + "/security", "--discovery-timeout", "120"};
    }
    std::vector<std::string> launch{COOP_BINARY,
                                    "launch",
                                    std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml",
                                    "--set",
                                    "timing.duration_s=6",
                                    "--profile",
                                    profileFor(transport),
                                    "--out",
                                    base + "/dds",
                                    "--domain",
                                    std::to_string(dds::test::testDomain()),
                                    "--topic-prefix",
                                    dds::test::testTopic()};
    launch.insert(launch.end(), security.begin(), security.end());
    ASSERT_EQ(runtime::runToEnd(launch, {base + ".log", true}), 0) << readFile(base + ".log");
  }
  const std::string actual = readFile(base + "/dds/timeseries.csv");
  ASSERT_GT(expected.size(), 10000u);
  EXPECT_EQ(actual.size(), expected.size());
  EXPECT_TRUE(actual == expected) << transport << ": the time series differs";
}

INSTANTIATE_TEST_SUITE_P(Transports, LockstepTransports,
                         ::testing::Values("intraprocess", "shared_memory", "udp"),
                         [](const auto& param) { return std::string(param.param); });
// Between processes under load, a security handshake stalls now and then; the node involved
// starts over with a new participant (retryStalledHandshakes, docs/security.md), and the run
// is still bit-identical.
INSTANTIATE_TEST_SUITE_P(Secure, LockstepTransports, ::testing::Values("secure"),
                         [](const auto& param) { return std::string(param.param); });

}  // namespace
}  // namespace coop
