// Deadline QoS per agent, and the shipped XML profiles: each loads and works; broken ones are
// refused naming the file and the profile.

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/security.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";

TEST(Deadline, AMissedDeadlineIsRaisedForTheAgentWhoseWriterStopped) {
  // One topic per agent, as the runtime uses: agent 1's publisher stops, agent 0's goes on.
  // A reader's deadline clock starts at its first sample, so each reader must have one before
  // agent 1 stops; and agent 0 publishes until every check is made, so that its reader's count
  // covers only time in which samples came.
  constexpr double kDeadline_s = 0.05;  // 12 writes of 4 ms each: a stall must be long to miss
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  writer_qos.deadline().period = compat::Duration(kDeadline_s);
  reader_qos.deadline().period = compat::Duration(kDeadline_s);
  const fdds::DomainParticipantQos qos =
      configureTransport(Transport::kSharedMemory, writer_qos, reader_qos);
  Participant simulator(test::testDomain(), qos, writer_qos, reader_qos);
  Participant controller(test::testDomain(), qos, writer_qos, reader_qos);
  std::vector<Writer<msg::AgentStateMsgPubSubType>> writers;
  std::vector<Reader<msg::AgentStateMsgPubSubType>> readers;
  for (int agent = 0; agent < 2; ++agent) {
    const std::string topic = test::testTopic("/agent_" + std::to_string(agent));
    writers.push_back(simulator.writer<msg::AgentStateMsgPubSubType>(topic));
    readers.push_back(controller.reader<msg::AgentStateMsgPubSubType>(topic));
  }
  // A writer delivers only to readers it has matched itself: the readers' side is not enough.
  ASSERT_TRUE(test::waitUntil(
      [&] {
        return readers[0].matched() == 1 && readers[1].matched() == 1 &&
               writers[0].matched() == 1 && writers[1].matched() == 1;
      },
      10));
  msg::AgentStateMsg sample;
  msg::AgentStateMsg sink;
  std::vector<bool> received(2, false);
  auto period = [&](int agents) {
    for (int agent = 0; agent < agents; ++agent) {
      writers[static_cast<std::size_t>(agent)].write(sample);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
    for (std::size_t agent = 0; agent < readers.size(); ++agent) {
      while (readers[agent].take(sink) == dds::TakeStatus::kTaken) {
        received[agent] = true;
      }
    }
  };
  ASSERT_TRUE(test::waitUntil(
      [&] {
        period(2);
        return received[0] && received[1];
      },
      10))
      << "a reader had no sample from its matched writer";
  const std::uint64_t before0 = readers[0].deadlineMissed();
  const std::uint64_t before1 = readers[1].deadlineMissed();
  const std::uint64_t offered_before1 = writers[1].deadlineMissed();
  // Agent 1 silent, agent 0 still publishing. Fast DDS's event thread reports the miss: on a
  // loaded machine it may come a while after the deadline.
  EXPECT_TRUE(test::waitUntil(
      [&] {
        period(1);
        return readers[1].deadlineMissed() > before1 &&
               writers[1].deadlineMissed() > offered_before1;
      },
      10.0))
      << "agent 1 stopped and its reader or writer missed no deadline";
  period(1);
  EXPECT_EQ(readers[0].deadlineMissed() - before0, 0u) << "agent 0 kept publishing";
}

class ShippedProfile : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedProfile, LoadsAndCarriesASample) {
  const ProfileSelection selection{kProfiles, GetParam()};
  ASSERT_NO_THROW(loadProfileSet(selection));
  Participant a(test::testDomain(), selection);
  Participant b(test::testDomain(), selection);
  auto writer = a.writer<msg::ReferenceStateMsgPubSubType>(test::testTopic());
  auto reader = b.reader<msg::ReferenceStateMsgPubSubType>(test::testTopic());
  ASSERT_TRUE(test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10));
  msg::ReferenceStateMsg sent;
  sent.header().sequence(42);
  msg::ReferenceStateMsg received;
  // Best-effort sets may drop the very first sample while the match settles: retry a little.
  ASSERT_TRUE(test::waitUntil(
      [&] {
        writer.write(sent);
        return reader.waitForData(0.05) && reader.take(received) == dds::TakeStatus::kTaken;
      },
      5));
  EXPECT_EQ(received.header().sequence(), 42u);
  // Reliable writers run transient local, readers volatile (keepAcknowledgedSamples).
  const bool reliable = summarizeProfileSet(selection).reliable;
  EXPECT_EQ(writer.raw()->get_qos().durability().kind,
            reliable ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS);
  EXPECT_EQ(reader.raw()->get_qos().durability().kind, fdds::VOLATILE_DURABILITY_QOS);
}

INSTANTIATE_TEST_SUITE_P(All, ShippedProfile,
                         ::testing::Values("shm_best_effort", "reliable", "lockstep_best_effort",
                                           "strict_deadline", "udp_loopback", "udp_reliable"));

// On Fast DDS 2.9.1 a reliable volatile writer runs transient local (2.9.1 can deadlock it,
// docs/runtime.md); Fast DDS 3 keeps it volatile. Either way a volatile reader that joins late
// gets only what is written after it matched.
TEST(ReliableWriters, RunTransientLocalOn29AndALateVolatileReaderGetsNoHistory) {
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  writer_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  writer_qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  reader_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  writer_qos.history().depth = 16;
  const fdds::DomainParticipantQos qos =
      configureTransport(Transport::kSharedMemory, writer_qos, reader_qos);
  Participant a(test::testDomain(), qos, writer_qos, reader_qos);
  Participant b(test::testDomain(), qos, writer_qos, reader_qos);
  const std::string topic = test::testTopic();
  auto writer = a.writer<msg::ReferenceStateMsgPubSubType>(topic);
  EXPECT_EQ(writer.raw()->get_qos().durability().kind, compat::kVolatileReliableWriterMayDeadlock
                                                           ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                           : fdds::VOLATILE_DURABILITY_QOS);
  msg::ReferenceStateMsg sent;
  for (std::uint64_t k = 1; k <= 5; ++k) {
    sent.header().sequence(k);
    ASSERT_TRUE(writer.write(sent));
  }
  auto reader = b.reader<msg::ReferenceStateMsgPubSubType>(topic);
  ASSERT_TRUE(test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10));
  sent.header().sequence(6);
  ASSERT_TRUE(writer.write(sent));
  msg::ReferenceStateMsg received;
  std::vector<std::uint64_t> taken;
  ASSERT_TRUE(test::waitUntil(
      [&] {
        reader.waitForData(0.05);
        while (reader.take(received) == dds::TakeStatus::kTaken) {
          taken.push_back(received.header().sequence());
        }
        return !taken.empty();
      },
      5));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // a replay would arrive by now
  while (reader.take(received) == dds::TakeStatus::kTaken) {
    taken.push_back(received.header().sequence());
  }
  EXPECT_EQ(taken, std::vector<std::uint64_t>{6});
}

// The volatile writers of a best-effort set made reliable: transient local on 2.9.1 only.
TEST(ReliableWriters, ABestEffortSetMadeReliableByAnOverrideRunsTransientLocalOn29) {
  ProfileSelection s{kProfiles, "shm_best_effort"};
  loadProfileSet(s);
  s.overrides.reliability = "reliable";
  Participant a(test::testDomain(), s);
  auto writer = a.writer<msg::ReferenceStateMsgPubSubType>(test::testTopic());
  EXPECT_EQ(writer.raw()->get_qos().reliability().kind, fdds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(writer.raw()->get_qos().durability().kind, compat::kVolatileReliableWriterMayDeadlock
                                                           ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                           : fdds::VOLATILE_DURABILITY_QOS);
}

// What the discovery-timeout errors print beside each unmatched endpoint.
TEST(RemoteEndpoints, AreCountedPerTopicFromDiscoveryUntilTheyLeave) {
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  const fdds::DomainParticipantQos qos =
      configureTransport(Transport::kSharedMemory, writer_qos, reader_qos);
  Participant a(test::testDomain(), qos, writer_qos, reader_qos);
  const std::string topic = test::testTopic();
  const std::string other = test::testTopic("/other");
  const auto writer = a.writer<msg::ReferenceStateMsgPubSubType>(topic);
  {
    Participant b(test::testDomain(), qos, writer_qos, reader_qos);
    const auto reader = b.reader<msg::ReferenceStateMsgPubSubType>(topic);
    EXPECT_NE(reader.raw(), nullptr);
    ASSERT_TRUE(test::waitUntil(
        [&] { return b.discoveredWriters(topic) == 1 && a.discoveredReaders(topic) == 1; }, 10));
    EXPECT_EQ(b.discoveredReaders(topic), 0);  // its own reader is not remote
    EXPECT_EQ(a.discoveredWriters(topic), 0);
    EXPECT_EQ(b.discoveredWriters(other), 0);
  }
  EXPECT_TRUE(test::waitUntil([&] { return a.discoveredReaders(topic) == 0; }, 10))
      << "the reader's participant left";
  EXPECT_NE(writer.raw(), nullptr);
}

// A remote participant's GUID prefix, told apart by its first byte.
compat::GuidPrefix prefix(std::uint8_t id) {
  compat::GuidPrefix p;
  p.value[0] = id;
  return p;
}

// What a node's wait for discovery reads to tell a stalled security handshake (handshake.hpp):
// a participant discovered and neither authenticated nor refused waits; nothing else does.
TEST(RemoteEndpoints, OnlyADiscoveredParticipantNeitherAuthenticatedNorRefusedWaits) {
  RemoteEndpoints remote;
  EXPECT_EQ(remote.longestUnauthenticatedS(), 0.0);
  remote.onParticipant(prefix(1), "", compat::Discovery::kDiscovered);
  remote.onParticipant(prefix(2), "", compat::Discovery::kDiscovered);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_GE(remote.longestUnauthenticatedS(), 0.02);
  EXPECT_EQ(remote.participants(), 2);
  remote.onAuthentication(prefix(1), true);
  remote.onAuthentication(prefix(3), false);  // refused before it was discovered: waits for nothing
  remote.onParticipant(prefix(3), "", compat::Discovery::kDiscovered);
  EXPECT_GE(remote.longestUnauthenticatedS(), 0.02) << "participant 2 still waits";
  EXPECT_EQ(remote.authenticated(), 1);
  remote.onParticipant(prefix(2), "", compat::Discovery::kRemoved);
  EXPECT_EQ(remote.longestUnauthenticatedS(), 0.0);
  EXPECT_EQ(remote.participants(), 2);
}

// Discovery's wait counts the matched endpoints of participants named as a run's nodes; the
// endpoints of any other participant, or of one gone, are listeners outside the run.
TEST(RemoteEndpoints, CountsOnlyTheEndpointsOfARunsNodes) {
  RemoteEndpoints remote;
  remote.onParticipant(prefix(1), runNodeName("agent_2"), compat::Discovery::kDiscovered);
  remote.onParticipant(prefix(2), "a monitor", compat::Discovery::kDiscovered);
  remote.onParticipant(prefix(3), runNodeName("recorder"), compat::Discovery::kDiscovered);
  EXPECT_EQ(remote.ofRunNodes({prefix(1), prefix(2), prefix(2), prefix(3), prefix(4)}), 2);
  remote.onParticipant(prefix(3), "", compat::Discovery::kRemoved);
  EXPECT_EQ(remote.ofRunNodes({prefix(1), prefix(3)}), 1);
  EXPECT_FALSE(isRunNodeName("coop-dds"));
  EXPECT_TRUE(isRunNodeName(runNodeName("")));
}

// The container sets address the compose network's hosts: they load here and carry samples
// only between the network namespaces of tests/docker (a participant here would send to
// 172.28.0.0/24 through this machine's own interfaces).
TEST(Profiles, ContainerSetsLoad) {
  const std::string file = std::string(COOP_SOURCE_DIR) + "/profiles/containers.xml";
  ASSERT_NO_THROW(loadProfileSet({file, "container_udp"}));
  ASSERT_NO_THROW(loadProfileSet({file, "container_udp_best_effort"}));
  EXPECT_TRUE(summarizeProfileSet({file, "container_udp"}).reliable);
  EXPECT_EQ(summarizeProfileSet({file, "container_udp"}).history_depth, 128);
  EXPECT_NEAR(summarizeProfileSet({file, "container_udp_best_effort"}).deadline_s, 0.005, 1e-12);
  ASSERT_NO_THROW(loadProfileSet({file, "container_ds"}));
  ASSERT_NO_THROW(loadProfileSet({file, "container_ds_best_effort"}));
  EXPECT_FALSE(summarizeProfileSet({file, "container_ds_best_effort"}).reliable);
  ASSERT_NO_THROW(loadProfileSet({file, "container_secure"}));
  EXPECT_TRUE(profileSetDeclaresSecurity({file, "container_secure"}));
  EXPECT_FALSE(profileSetDeclaresSecurity({file, "container_udp"}));
  // container_secure is container_udp with the plugins: the same QoS where summaries look.
  const ProfileSummary plain = summarizeProfileSet({file, "container_udp"});
  const ProfileSummary secure = summarizeProfileSet({file, "container_secure"});
  EXPECT_EQ(secure.reliable, plain.reliable);
  EXPECT_EQ(secure.history_depth, plain.history_depth);
  EXPECT_EQ(secure.deadline_s, plain.deadline_s);
}

TEST(Profiles, SummariesMatchTheirIntent) {
  loadProfileSet({kProfiles, "shm_best_effort"});
  EXPECT_FALSE(summarizeProfileSet({kProfiles, "shm_best_effort"}).reliable);
  EXPECT_TRUE(summarizeProfileSet({kProfiles, "reliable"}).reliable);
  EXPECT_NEAR(summarizeProfileSet({kProfiles, "strict_deadline"}).deadline_s, 0.0015, 1e-12);
  // The real-time sets carry none: its timer's re-arm per sample was a wake-up a period.
  EXPECT_EQ(summarizeProfileSet({kProfiles, "shm_best_effort"}).deadline_s, 0.0);
  EXPECT_EQ(summarizeProfileSet({kProfiles, "udp_loopback"}).deadline_s, 0.0);
}

TEST(Profiles, TheRealTimeSetCrossesTheSharedMemoryTransportNotDataSharing) {
  // Data sharing gives each reader a listener thread that woke about twice a sample; the
  // transport's one receive thread takes every agent's command (docs/benchmarks.md).
  const ProfileSelection real_time{kProfiles, "shm_best_effort"};
  loadProfileSet(real_time);
  for (const char* kind : {"state", "command", "status", "reference", "progress"}) {
    EXPECT_FALSE(dataSharingOf(real_time, kind)) << kind;
  }
  ProfileSelection overridden = real_time;
  overridden.overrides.transport = "data_sharing";
  EXPECT_TRUE(dataSharingOf(overridden, "command"));
}

std::string errorOf(const ProfileSelection& s) {
  try {
    loadProfileSet(s);
  } catch (const ProfileError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Profiles, AnUnknownProfileNameIsRefusedNamingItAndTheSetsThere) {
  const std::string error = errorOf({kProfiles, "fastest"});
  EXPECT_NE(error.find("coop.xml: profile 'fastest' is not defined"), std::string::npos) << error;
  EXPECT_NE(error.find("reliable"), std::string::npos) << error;  // lists what exists
}

TEST(Profiles, AMissingOrBrokenFileIsRefusedNamingIt) {
  EXPECT_NE(errorOf({"/nonexistent/profiles.xml", "reliable"})
                .find("/nonexistent/profiles.xml: cannot be opened"),
            std::string::npos);
  const std::string broken = std::string(COOP_TEST_TMP_DIR) + "/broken_profiles.xml";
  std::ofstream(broken)
      << "<profiles xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
         "  <participant profile_name=\"half\">\n";
  const std::string error = errorOf({broken, "half"});
  EXPECT_NE(error.find("broken_profiles.xml: Fast DDS rejected the file"), std::string::npos)
      << error;
  // A well-formed file that lacks the writer and reader profiles of the set.
  const std::string partial = std::string(COOP_TEST_TMP_DIR) + "/partial_profiles.xml";
  std::ofstream(partial)
      << "<profiles xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
         "  <participant profile_name=\"lonely\"><rtps/></participant>\n</profiles>\n";
  const std::string missing = errorOf({partial, "lonely"});
  EXPECT_NE(missing.find("partial_profiles.xml: profile 'lonely' is not defined"),
            std::string::npos)
      << missing;
}

// The text of `file`'s <kind profile_name="name"> element, its name taken out; "" if absent.
std::string profileText(const std::string& file, const std::string& kind, const std::string& name) {
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string open = "<" + kind + " profile_name=\"" + name + "\">";
  const std::size_t begin = text.find(open);
  if (begin == std::string::npos) {
    return "";
  }
  const std::size_t end = text.find("</" + kind + ">", begin);
  return text.substr(begin + open.size(), end - begin - open.size());
}

// Fast DDS profiles cannot name a base, so the real-time discovery-server set repeats the
// participant of container_ds and the QoS of container_udp_best_effort: the copies must not
// drift apart.
TEST(Profiles, TheRealTimeDiscoveryServerSetRepeatsItsTwoSourcesExactly) {
  const std::string file = std::string(COOP_SOURCE_DIR) + "/profiles/containers.xml";
  const std::string participant = profileText(file, "participant", "container_ds");
  ASSERT_FALSE(participant.empty());
  EXPECT_EQ(profileText(file, "participant", "container_ds_best_effort"), participant);
  for (const char* kind : {"data_writer", "data_reader"}) {
    const std::string suffix = kind == std::string("data_writer") ? ".writer" : ".reader";
    const std::string qos = profileText(file, kind, "container_udp_best_effort" + suffix);
    ASSERT_FALSE(qos.empty()) << kind;
    EXPECT_EQ(profileText(file, kind, "container_ds_best_effort" + suffix), qos) << kind;
  }
}

TEST(Profiles, TheEnvironmentVariableChoosesTheFileUnlessTheCommandLineDoes) {
  ::setenv("FASTRTPS_DEFAULT_PROFILES_FILE", "/from/env.xml", 1);
  EXPECT_EQ(resolveProfileFile("", "fallback.xml"), "/from/env.xml");
  EXPECT_EQ(resolveProfileFile("/from/cli.xml", "fallback.xml"), "/from/cli.xml");
  ::unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  EXPECT_EQ(resolveProfileFile("", "fallback.xml"), "fallback.xml");
}

}  // namespace
}  // namespace coop::dds
