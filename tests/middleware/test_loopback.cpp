// Every IDL type, writer to reader inside one process, over each transport: intraprocess
// delivery, data sharing, the shared-memory transport and UDPv4 on loopback. One test per type
// and transport, each on its own domain and topic.

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/transports.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/geometryPubSubTypes.h"
#include "coop/msg/headerPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "loopback_support.hpp"
#include "msg_fill.hpp"

namespace coop::dds {
namespace {

using msg::test::ValueSource;

template <typename PubSub>
void roundTrip(Transport transport) {
  fdds::DataWriterQos writer_qos = fdds::DATAWRITER_QOS_DEFAULT;
  fdds::DataReaderQos reader_qos = fdds::DATAREADER_QOS_DEFAULT;
  writer_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  reader_qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  fdds::DomainParticipantQos qos = configureTransport(transport, writer_qos, reader_qos);
  const int domain = test::testDomain();
  Participant sender = test::numberedParticipant(domain, qos, 0, writer_qos, reader_qos);
  Participant receiver = test::numberedParticipant(domain, qos, 1, writer_qos, reader_qos);
  const std::string topic = test::testTopic();
  Writer<PubSub> writer = sender.writer<PubSub>(topic);
  Reader<PubSub> reader = receiver.reader<PubSub>(topic);
  ASSERT_TRUE(test::waitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10.0))
      << "no discovery over " << transportName(transport);

  typename PubSub::type sent;
  ValueSource values;
  msg::test::fill(sent, values);
  ASSERT_TRUE(writer.write(sent));
  ASSERT_TRUE(reader.waitForData(5.0)) << "nothing arrived over " << transportName(transport);
  typename PubSub::type received;
  ASSERT_EQ(reader.take(received), dds::TakeStatus::kTaken);
  EXPECT_TRUE(received == sent);
}

struct TypeCase {
  const char* name;
  std::function<void(Transport)> run;
};

const std::vector<TypeCase>& typeCases() {
  static const std::vector<TypeCase> cases = {
      {"Vector3", roundTrip<msg::Vector3PubSubType>},
      {"Point", roundTrip<msg::PointPubSubType>},
      {"Quaternion", roundTrip<msg::QuaternionPubSubType>},
      {"Pose", roundTrip<msg::PosePubSubType>},
      {"Twist", roundTrip<msg::TwistPubSubType>},
      {"Accel", roundTrip<msg::AccelPubSubType>},
      {"Wrench", roundTrip<msg::WrenchPubSubType>},
      {"CartesianState", roundTrip<msg::CartesianStatePubSubType>},
      {"Time", roundTrip<msg::TimePubSubType>},
      {"Header", roundTrip<msg::HeaderPubSubType>},
      {"JointState", roundTrip<msg::JointStatePubSubType>},
      {"AgentStateMsg", roundTrip<msg::AgentStateMsgPubSubType>},
      {"ExternalWrenchMsg", roundTrip<msg::ExternalWrenchMsgPubSubType>},
      {"ReferenceStateMsg", roundTrip<msg::ReferenceStateMsgPubSubType>},
      {"JointTorqueCommandMsg", roundTrip<msg::JointTorqueCommandMsgPubSubType>},
      {"ObjectStateMsg", roundTrip<msg::ObjectStateMsgPubSubType>},
      {"AgentPlantStatus", roundTrip<msg::AgentPlantStatusPubSubType>},
      {"PlantStatusMsg", roundTrip<msg::PlantStatusMsgPubSubType>},
      {"RecorderProgressMsg", roundTrip<msg::RecorderProgressMsgPubSubType>},
  };
  return cases;
}

class Loopback : public ::testing::TestWithParam<std::tuple<std::size_t, Transport>> {};

TEST_P(Loopback, SampleArrivesUnchanged) {
  const auto [type, transport] = GetParam();
  typeCases()[type].run(transport);
}

INSTANTIATE_TEST_SUITE_P(
    AllTypesAndTransports, Loopback,
    ::testing::Combine(::testing::Range<std::size_t>(0, 19),
                       ::testing::Values(Transport::kIntraprocess, Transport::kDataSharing,
                                         Transport::kSharedMemory, Transport::kUdpLoopback)),
    [](const ::testing::TestParamInfo<Loopback::ParamType>& param_info) {
      return std::string(typeCases()[std::get<0>(param_info.param)].name) + "_" +
             transportName(std::get<1>(param_info.param));
    });

TEST(LoopbackCases, CoverEveryGeneratedType) {
  EXPECT_EQ(typeCases().size(), 19u);  // add new IDL types to typeCases() and to the Range above
}

}  // namespace
}  // namespace coop::dds
