// What experiments rely on in the middleware: the latency histogram, QoS overrides of a profile
// set, the enforced latency budget, and the test UDP transport that really drops.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";

TEST(LatencyHistogram, QuantilesAreWithinTheBinWidthAndTheMaximumIsExact) {
  LatencyHistogram h;
  for (int us = 1; us <= 1000; ++us) {
    h.add(static_cast<double>(us));
  }
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_DOUBLE_EQ(h.max(), 1000.0);
  EXPECT_NEAR(h.quantile(0.5), 500.0, 500.0 * 0.02);
  EXPECT_NEAR(h.quantile(0.99), 990.0, 990.0 * 0.02);
  EXPECT_LE(h.quantile(1.0), 1000.0);
}

TEST(LatencyHistogram, SamplesBelowOneMicrosecondAndNegativeAgesAreKeptApart) {
  LatencyHistogram h;
  h.add(-20.0);  // a clock behind the writer's
  h.add(0.5);
  h.add(100.0);
  EXPECT_EQ(h.count(), 3u);
  EXPECT_EQ(h.quantile(0.0), 0.0);
  EXPECT_NEAR(h.quantile(1.0), 100.0, 2.0);
  EXPECT_EQ(h.toJson().at("bins").at("-1").get<int>(), 2);
}

TEST(LatencyHistogram, AJsonRoundTripAndAMergeKeepEveryCount) {
  LatencyHistogram a;
  LatencyHistogram b;
  for (int i = 0; i < 100; ++i) {
    a.add(10.0 + i);
    b.add(5000.0 + i);
  }
  LatencyHistogram merged = LatencyHistogram::fromJson(a.toJson());
  merged.merge(LatencyHistogram::fromJson(b.toJson()));
  EXPECT_EQ(merged.count(), 200u);
  EXPECT_DOUBLE_EQ(merged.max(), 5099.0);
  EXPECT_NEAR(merged.quantile(0.25), 59.0, 59.0 * 0.02);  // rank 49 of 200: a's 50th
  EXPECT_NEAR(merged.quantile(0.75), 5050.0, 5050.0 * 0.02);
  nlohmann::json other = a.toJson();
  other["ratio"] = 1.1;
  EXPECT_THROW(LatencyHistogram::fromJson(other), std::invalid_argument);
}

TEST(QosOverride, TheSummaryOfASetShowsItsOverrides) {
  ProfileSelection s{kProfiles, "strict_deadline"};
  loadProfileSet(s);
  s.overrides.reliability = "reliable";
  s.overrides.history_depth = 64;
  s.overrides.deadline_s = 0.002;
  const ProfileSummary summary = summarizeProfileSet(s);
  EXPECT_TRUE(summary.reliable);
  EXPECT_EQ(summary.history_depth, 64);
  EXPECT_NEAR(summary.deadline_s, 0.002, 1e-12);
}

std::string overrideError(const QosOverride& o) {
  try {
    checkQosOverride(o);
  } catch (const ProfileError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(QosOverride, AnOverrideThatCannotApplyIsRefusedNamingItsFieldAndValue) {
  QosOverride o;
  o.transport = "tcp";
  EXPECT_NE(overrideError(o).find("transport: must be one of: intraprocess,"), std::string::npos)
      << overrideError(o);
  EXPECT_NE(overrideError(o).find("found 'tcp'"), std::string::npos) << overrideError(o);
  o = {};
  o.drop_data_percent = 10;
  o.transport = "shared_memory";
  EXPECT_NE(overrideError(o).find("loss_percent=10"), std::string::npos);
  EXPECT_NE(overrideError(o).find("udp_loopback"), std::string::npos);
  o = {};
  o.reliability = "sometimes";
  EXPECT_NE(overrideError(o).find("reliability: must be one of: best_effort, reliable, found "
                                  "'sometimes'"),
            std::string::npos);
  o = {};
  o.deadline_s = 7200.0;
  EXPECT_NE(overrideError(o).find("deadline_ms: must be in (0, 3.6e+06] ms, found '7200000'"),
            std::string::npos)
      << overrideError(o);
  o = {};
  o.transport = "udp_loopback";
  o.drop_data_percent = 10;
  EXPECT_EQ(overrideError(o), "(accepted)");
}

// A sample older than its topic's budget when taken is a violation; a fresh one is not.
TEST(LatencyBudget, ASampleOlderThanTheBudgetIsCountedAndAFreshOneIsNot) {
  ProfileSelection s{kProfiles, "shm_best_effort"};
  loadProfileSet(s);
  s.overrides.reliability = "reliable";  // both samples must arrive
  s.overrides.history_depth = 8;
  Participant a(test::testDomain(), s);
  Participant b(test::testDomain(), s);
  // "state" topics carry the 0.5 ms budget of the shm_best_effort.state profiles.
  const std::string topic = test::testTopic("/state");
  auto writer = a.writer<msg::AgentStateMsgPubSubType>(topic);
  auto reader = b.reader<msg::AgentStateMsgPubSubType>(topic);
  ASSERT_TRUE(test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10));
  msg::AgentStateMsg m;
  compat::Time now;
  compat::Time::now(now);
  compat::Time old(now.seconds - 1, now.nanosec);  // a second old
  ASSERT_TRUE(compat::ok(writer.raw()->write_w_timestamp(&m, fdds::HANDLE_NIL, old)));
  // The other stamped 10 s ahead: its age is negative, within any budget, however late it is
  // taken on a loaded machine.
  compat::Time ahead(now.seconds + 10, now.nanosec);
  ASSERT_TRUE(compat::ok(writer.raw()->write_w_timestamp(&m, fdds::HANDLE_NIL, ahead)));
  int taken = 0;
  ASSERT_TRUE(test::waitUntil(
      [&] {
        taken += reader.take(m) == TakeStatus::kTaken ? 1 : 0;
        return taken == 2;
      },
      5));
  const nlohmann::json report = b.readerReport().at(0);
  EXPECT_EQ(report.at("kind"), "state");
  EXPECT_DOUBLE_EQ(report.at("latency_budget_us").get<double>(), 500.0);
  EXPECT_EQ(report.at("budget_violations").get<int>(), 1);
  EXPECT_GT(report.at("one_way_us").at("max").get<double>(), 0.9e6);
  EXPECT_LT(report.at("one_way_us").at("p50").get<double>(), 0.0 + 1.0);  // the one ahead
  EXPECT_EQ(report.at("one_way_us").at("count").get<int>(), 2);
}

// Fast DDS's test UDPv4 transport drops the asked share of data messages, and the best-effort
// reader counts each gap as a lost sample.
TEST(LossyTransport, AboutTheAskedShareOfSamplesIsLostAndCounted) {
  ProfileSelection s{kProfiles, "udp_loopback"};
  loadProfileSet(s);
  s.overrides.transport = "udp_loopback";
  s.overrides.drop_data_percent = 30;
  s.overrides.history_depth = 100;  // the reader keeps what arrives: only the network loses
  Participant a(test::testDomain(), s);
  Participant b(test::testDomain(), s);
  const std::string topic = test::testTopic("/reference");
  auto writer = a.writer<msg::ReferenceStateMsgPubSubType>(topic);
  auto reader = b.reader<msg::ReferenceStateMsgPubSubType>(topic);
  ASSERT_TRUE(test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10));
  msg::ReferenceStateMsg m;
  int received = 0;
  const int sent = 1000;
  for (int i = 0; i < sent; ++i) {
    m.header().sequence(static_cast<std::uint64_t>(i));
    writer.write(m);
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    while (reader.take(m) == TakeStatus::kTaken) {
      ++received;
    }
  }
  test::waitUntil(
      [&] {
        while (reader.take(m) == TakeStatus::kTaken) {
          ++received;
        }
        return false;
      },
      0.2);
  const auto lost =
      reader.raw() != nullptr ? b.readerReport().at(0).at("samples_lost").get<int>() : -1;
  EXPECT_GT(received, sent * 55 / 100);
  EXPECT_LT(received, sent * 85 / 100);
  // The trailing samples after the last received one leave no gap to see.
  EXPECT_NEAR(lost, sent - received, 10);
}

}  // namespace
}  // namespace coop::dds
