// The distributed runtime in lockstep changes no number: its run folder's time series is
// bit-identical to the in-process run's.

#include <gtest/gtest.h>

#include <cstdlib>

#include "../core/test_support.hpp"
#include "../middleware/loopback_support.hpp"
#include "coop/core/run/run_scenario.hpp"
#include "coop/middleware/profiles.hpp"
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

TEST(LockstepRuntime, BestEffortLockstepIsBitIdenticalToo) {
  // Without acknowledgements; a lost sample would stop the run with an error, not change it.
  expectIdentical("decentralized", {"timing.duration_s=6"}, "lockstep_best_effort");
}

// The delayed chain (delay lines, the II.G and II.H estimates, the ordering of neighbour
// samples) over each way a sample can travel: intraprocess (every node a thread of this
// process), shared memory and UDP loopback (a process per node, through `coop launch`).
class LockstepTransports : public ::testing::TestWithParam<const char*> {};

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
    const std::string command =
        std::string(COOP_BINARY) + " launch " + COOP_SOURCE_DIR +
        "/scenarios/decentralized.yaml --set timing.duration_s=6 --profile " +
        (transport == "udp" ? "udp_reliable" : "reliable") + " --out '" + base + "/dds' --domain " +
        std::to_string(dds::test::testDomain()) + " --topic-prefix '" + dds::test::testTopic() +
        "' > '" + base + ".log' 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << readFile(base + ".log");
  }
  const std::string actual = readFile(base + "/dds/timeseries.csv");
  ASSERT_GT(expected.size(), 10000u);
  EXPECT_EQ(actual.size(), expected.size());
  EXPECT_TRUE(actual == expected) << transport << ": the time series differs";
}

INSTANTIATE_TEST_SUITE_P(Transports, LockstepTransports,
                         ::testing::Values("intraprocess", "shared_memory", "udp"),
                         [](const auto& param) { return std::string(param.param); });

}  // namespace
}  // namespace coop
