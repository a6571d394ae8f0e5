// The distributed runtime in lockstep changes no number: its run folder's time series is
// bit-identical to the in-process run's.

#include <gtest/gtest.h>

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

void expectIdentical(const std::string& name, const std::vector<std::string>& overrides,
                     const std::string& profile = "reliable") {
  const Scenario s =
      loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/" + name + ".yaml", overrides);
  const std::string base = std::string(COOP_TEST_TMP_DIR) + "/" + dds::test::testTopic();
  runScenario(s, base + "/in_process");
  const nlohmann::json summary =
      runtime::runInOneProcess(s, lockstepOptions(base + "/dds", profile));
  const std::string expected = readFile(base + "/in_process/timeseries.csv");
  const std::string actual = readFile(base + "/dds/timeseries.csv");
  ASSERT_GT(expected.size(), 10000u);
  EXPECT_EQ(actual.size(), expected.size());
  EXPECT_TRUE(actual == expected) << "the DDS run's time series differs from the in-process run";
  EXPECT_EQ(summary["mode"], "lockstep_dds");
}

TEST(LockstepRuntime, CentralizedRunIsBitIdenticalToTheInProcessRun) {
  expectIdentical("centralized", {});
}

TEST(LockstepRuntime, DelayedChainIsBitIdenticalToTheInProcessRun) {
  // The delay lines, the II.G and II.H estimates and the ordering of neighbour samples.
  expectIdentical("decentralized", {"timing.duration_s=6"});
}

TEST(LockstepRuntime, BestEffortLockstepIsBitIdenticalToo) {
  // Without acknowledgements; a lost sample would stop the run with an error, not change it.
  expectIdentical("decentralized", {"timing.duration_s=6"}, "lockstep_best_effort");
}

}  // namespace
}  // namespace coop
