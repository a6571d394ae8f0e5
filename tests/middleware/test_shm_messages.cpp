// Shared memory: every message over the transport is read to its end, and the sweep after a run
// keeps what a live process holds.
//
// Every message over the shared-memory transport is read to its end: no submessage of a bad
// length, no stale bytes parsed as one. Fast DDS 3.1.2 built with statistics (Debian's) ends each
// shared-memory message in 60 bytes left from earlier messages once its segment has wrapped;
// compat::prepareTransports hands the transport messages it sizes right
// (docs/fastdds_versions.md, Shared memory on 3.1.2). A small segment wraps within a few
// hundred messages.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <fastdds/dds/log/Log.hpp>
#include <filesystem>
#include <memory>
#include <string>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/shared_memory.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/plantPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

using Log = fdds::Log;

// Counts Fast DDS's warnings about a message it could not parse to its end.
class BadSubmessages final : public fdds::LogConsumer {
 public:
  explicit BadSubmessages(std::shared_ptr<std::atomic<int>> count) : count_(std::move(count)) {}
  void Consume(const Log::Entry& entry) override {
    if (entry.message.find("SubMsg of invalid length") != std::string::npos ||
        entry.message.find("PAD messages not yet implemented") != std::string::npos) {
      count_->fetch_add(1);
    }
  }

 private:
  std::shared_ptr<std::atomic<int>> count_;
};

// Fast DDS's log is process-wide: the test's consumer and verbosity go when it ends.
struct LogWatch {
  std::shared_ptr<std::atomic<int>> bad = std::make_shared<std::atomic<int>>(0);
  LogWatch() {
    Log::ClearConsumers();
    Log::RegisterConsumer(std::make_unique<BadSubmessages>(bad));
    Log::SetVerbosity(Log::Kind::Warning);
  }
  ~LogWatch() {
    Log::Flush();
    Log::Reset();
  }
};

TEST(SharedMemoryMessages, AreReadToTheirEndAfterTheSegmentWraps) {
  LogWatch watch;
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  writer_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  reader_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  writer_qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  reader_qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  fdds::DomainParticipantQos qos =
      configureTransport(Transport::kSharedMemory, writer_qos, reader_qos);
  // 64 kB: the 2000 samples below (about 200 bytes a message) go round the segment six times.
  for (auto& t : qos.transport().user_transports) {
    if (auto shm = std::dynamic_pointer_cast<compat::SharedMemDescriptor>(t)) {
      shm->segment_size(64 * 1024);
    }
  }
  const int domain = test::testDomain();
  Participant sender = test::numberedParticipant(domain, qos, 0, writer_qos, reader_qos);
  Participant receiver = test::numberedParticipant(domain, qos, 1, writer_qos, reader_qos);
  const std::string topic = test::testTopic();
  auto writer = sender.writer<msg::RecorderProgressMsgPubSubType>(topic);
  auto reader = receiver.reader<msg::RecorderProgressMsgPubSubType>(topic);
  ASSERT_TRUE(test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10.0))
      << "no discovery over shared memory";
  constexpr int kSamples = 2000;
  int received = 0;
  msg::RecorderProgressMsg m;
  for (int i = 0; i < kSamples; ++i) {
    m.header().sequence(static_cast<std::uint64_t>(i));
    ASSERT_TRUE(writer.write(m)) << "sample " << i;
    while (reader.take(m) == TakeStatus::kTaken) {
      ++received;
    }
  }
  ASSERT_TRUE(test::waitUntil(
      [&] {
        while (reader.take(m) == TakeStatus::kTaken) {
          ++received;
        }
        return received == kSamples;
      },
      10.0))
      << received << " of " << kSamples << " samples arrived";
  Log::Flush();
  EXPECT_EQ(watch.bad->load(), 0)
      << "Fast DDS read submessages of a bad length in shared-memory messages";
}

// The sweep after a run removes what no live process holds: a lock file held open (as Fast DDS
// holds a port's with flock) stays, and goes once it is closed.
TEST(SharedMemorySweep, KeepsALockFileHeldOpenAndRemovesItOnceClosed) {
  const std::set<std::string> before = sharedMemorySegments();
  const std::string name = "fastdds_coop_test_" + std::to_string(getpid()) + "_el";
  const std::string path = "/dev/shm/" + name;
  const int fd = open(path.c_str(), O_CREAT | O_RDWR, 0644);
  ASSERT_GE(fd, 0) << path;
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(sharedMemoryInUse().count(name), 1u);
  removeStaleSegments(before);
  EXPECT_TRUE(std::filesystem::exists(path)) << "a held lock file was removed";
  close(fd);
  EXPECT_EQ(sharedMemoryInUse().count(name), 0u);
  removeStaleSegments(before);
  EXPECT_FALSE(std::filesystem::exists(path)) << "a lock file nobody holds was kept";
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace coop::dds
