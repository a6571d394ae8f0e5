// A sample whose CDR encapsulation header Fast CDR does not know is refused by the reader, and
// the process lives on. Found by the wire fuzz target (tests/fuzz/regressions/wire): the
// generated deserialize let Fast CDR's BadParamException out of the reader's take.

#include <fastcdr/exceptions/Exception.h>
#include <gtest/gtest.h>

#include <string>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/middleware/wire_type.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

using SerializedPayload_t = compat::SerializedPayload;
constexpr std::uint32_t kCorruptAgentId = 666;

// Serializes as the generated type does; a sample from agent 666 goes out with an encapsulation
// kind byte of 0x80, which Fast CDR does not know.
class CorruptingAgentStateType : public compat::RewritingType<msg::AgentStateMsgPubSubType> {
 public:
  void rewrite(const msg::AgentStateMsg& sample, SerializedPayload_t& payload) override {
    if (sample.header().agent_id() == kCorruptAgentId) {
      payload.data[1] = 0x80;
    }
  }
};

SerializedPayload_t serialized(msg::AgentStateMsg& sample) {
  msg::AgentStateMsgPubSubType type;
  SerializedPayload_t payload(compat::serializedSize(type, sample));
  EXPECT_TRUE(compat::serialize(type, sample, payload));
  return payload;
}

// fastddsgen 2.3's deserialize lets Fast CDR's exception out; fastddsgen 4's returns false.
bool generatedRefuses(SerializedPayload_t& payload) {
  msg::AgentStateMsgPubSubType generated;
  msg::AgentStateMsg out;
  try {
    return !compat::deserialize(generated, payload, out);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return true;
  }
}

TEST(WireType, RefusesAnUnknownEncapsulationThatTheGeneratedTypeRefusesOrThrowsOn) {
  msg::AgentStateMsg sample;
  sample.header().agent_id(7);
  for (const std::uint8_t byte_1 : {0x80, 0xff}) {
    SerializedPayload_t payload = serialized(sample);
    payload.data[1] = byte_1;
    msg::AgentStateMsg out;
    EXPECT_TRUE(generatedRefuses(payload))
        << "Fast CDR accepts encapsulation byte " << int(byte_1) << ": this test is wrong";
    WireType<msg::AgentStateMsgPubSubType> wire;
    EXPECT_FALSE(compat::deserialize(wire, payload, out)) << int(byte_1);
  }
  SerializedPayload_t nonzero_first = serialized(sample);
  nonzero_first.data[0] = 0x01;
  msg::AgentStateMsg out;
  WireType<msg::AgentStateMsgPubSubType> wire;
  EXPECT_FALSE(compat::deserialize(wire, nonzero_first, out));
}

TEST(WireType, DeserializesAValidPayloadAsTheGeneratedTypeDoes) {
  msg::AgentStateMsg sample;
  sample.header().agent_id(7);
  sample.joints().joint_count(3);
  sample.joints().position()[2] = 0.25;
  SerializedPayload_t payload = serialized(sample);
  msg::AgentStateMsg out;
  WireType<msg::AgentStateMsgPubSubType> wire;
  ASSERT_TRUE(compat::deserialize(wire, payload, out));
  EXPECT_TRUE(out == sample);
}

TEST(WireType, AReaderDropsASampleWithAnUnknownEncapsulationAndTakesTheNext) {
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  writer_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  reader_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  fdds::DomainParticipantQos qos =
      configureTransport(Transport::kUdpLoopback, writer_qos, reader_qos);
  const int domain = test::testDomain();
  Participant sender = test::numberedParticipant(domain, qos, 0, writer_qos, reader_qos);
  Participant receiver = test::numberedParticipant(domain, qos, 1, writer_qos, reader_qos);
  const std::string topic = test::testTopic();
  Writer<CorruptingAgentStateType> writer = sender.writer<CorruptingAgentStateType>(topic);
  Reader<msg::AgentStateMsgPubSubType> reader =
      receiver.reader<msg::AgentStateMsgPubSubType>(topic);
  ASSERT_TRUE(
      test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10.0));

  msg::AgentStateMsg bad;
  bad.header().agent_id(kCorruptAgentId);
  ASSERT_TRUE(writer.write(bad));
  ASSERT_TRUE(writer.waitForAcknowledgments(5.0));
  msg::AgentStateMsg good;
  good.header().agent_id(3);
  ASSERT_TRUE(writer.write(good));
  ASSERT_TRUE(writer.waitForAcknowledgments(5.0));

  // Both samples are in the reader's history; the take skips the one it cannot deserialize.
  msg::AgentStateMsg taken;
  ASSERT_EQ(reader.take(taken), TakeStatus::kTaken);
  EXPECT_EQ(taken.header().agent_id(), 3u);
  EXPECT_EQ(reader.take(taken), TakeStatus::kNoSample);
}

}  // namespace
}  // namespace coop::dds
