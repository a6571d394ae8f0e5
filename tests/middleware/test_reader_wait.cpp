// Reader::waitForData blocks until a sample arrives after a take found the reader empty, over
// each transport. Fast DDS 2.9's own wait (wait_for_unread_message) trusts an unread count that
// drifts from the history when two writers share a topic of history depth one: it then returns
// at once with nothing to take, and a real-time loop that waits on it spins (docs/runtime.md,
// Design notes).

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/headerPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

class ReaderWait : public ::testing::TestWithParam<Transport> {};

// Two writers of a newest-sample-only topic, a burst from each with the reader not taking, then
// a drain: the wait must then block for its timeout, and end early when a sample comes.
TEST_P(ReaderWait, BlocksOnceDrainedWhateverTwoWritersLeftInTheHistory) {
  const Transport transport = GetParam();
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  writer_qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  reader_qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  writer_qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  writer_qos.history().depth = 1;
  reader_qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  reader_qos.history().depth = 1;
  fdds::DomainParticipantQos qos = configureTransport(transport, writer_qos, reader_qos);
  const int domain = test::testDomain();
  Participant first = test::numberedParticipant(domain, qos, 0, writer_qos, reader_qos);
  Participant second = test::numberedParticipant(domain, qos, 1, writer_qos, reader_qos);
  Participant receiver = test::numberedParticipant(domain, qos, 2, writer_qos, reader_qos);
  const std::string topic = test::testTopic();
  Writer<msg::HeaderPubSubType> a = first.writer<msg::HeaderPubSubType>(topic);
  Writer<msg::HeaderPubSubType> b = second.writer<msg::HeaderPubSubType>(topic);
  Reader<msg::HeaderPubSubType> reader = receiver.reader<msg::HeaderPubSubType>(topic);
  ASSERT_TRUE(test::waitUntil(
      [&] { return a.matched() == 1 && b.matched() == 1 && reader.matched() == 2; }, 10.0))
      << "no discovery over " << transportName(transport);

  msg::Header h;
  for (std::uint64_t k = 0; k < 500; ++k) {
    h.sequence(k);
    a.write(h);
    b.write(h);
  }
  ASSERT_TRUE(reader.waitForData(5.0)) << "nothing arrived over " << transportName(transport);
  // The burst is in once 200 ms pass without a sample (a loaded machine delivers it slowly);
  // a reader that kept waking with nothing to take would fail below, so 10 s bound the drain.
  const auto drain = Clock::now();
  do {
    while (reader.take(h) == TakeStatus::kTaken) {
    }
  } while (reader.waitForData(0.2) && secondsSince(drain) < 10.0);
  const auto start = Clock::now();
  EXPECT_FALSE(reader.waitForData(0.1)) << "woke with nothing to take";
  EXPECT_GE(secondsSince(start), 0.09) << "did not wait";

  a.write(h);
  ASSERT_TRUE(reader.waitForData(5.0)) << "the next sample did not wake it";
  EXPECT_EQ(reader.take(h), TakeStatus::kTaken);
}

INSTANTIATE_TEST_SUITE_P(Transports, ReaderWait,
                         ::testing::Values(Transport::kIntraprocess, Transport::kDataSharing,
                                           Transport::kSharedMemory, Transport::kUdpLoopback),
                         [](const ::testing::TestParamInfo<Transport>& param_info) {
                           return std::string(transportName(param_info.param));
                         });

}  // namespace
}  // namespace coop::dds
