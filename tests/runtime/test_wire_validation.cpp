// A sample on the wire with non-finite numbers is refused by name: the agent stops with an error
// naming the topic and the step, and never feeds it to the control law.

#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "../middleware/loopback_support.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/runtime.hpp"
#include "coop/runtime/topology.hpp"

namespace coop {
namespace {

TEST(WireValidation, AnAgentRefusesANonFiniteStateNamingTopicAndStep) {
  runtime::Options o;
  o.profiles = {std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml", "reliable"};
  dds::loadProfileSet(o.profiles);
  o.domain = dds::test::testDomain();
  o.topic_prefix = dds::test::testTopic();
  o.discovery_timeout_s = 10;
  o.step_timeout_s = 3;
  const Scenario s = loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/centralized.yaml");

  // This test plays the simulator and the recorder around agent 1.
  const runtime::Topology topics(s, o.mode, o.topic_prefix);
  using runtime::TopicKind;
  dds::ProfileSelection as_nodes = o.profiles;
  as_nodes.run_node = true;  // the agent counts only nodes of its run in its discovery wait
  dds::Participant peer(o.domain, as_nodes);
  auto state = peer.writer<msg::AgentStateMsgPubSubType>(topics.name(TopicKind::kState, 0));
  auto reference =
      peer.reader<msg::ReferenceStateMsgPubSubType>(topics.name(TopicKind::kReference, 0));
  auto command =
      peer.reader<msg::JointTorqueCommandMsgPubSubType>(topics.name(TopicKind::kCommand, 0));
  auto command_as_recorder =
      peer.reader<msg::JointTorqueCommandMsgPubSubType>(topics.name(TopicKind::kCommand, 0));
  auto ready = peer.reader<msg::RecorderProgressMsgPubSubType>(topics.name(TopicKind::kReady));
  // The agent waits until its reference and command reach their usual readers.
  ASSERT_NE(reference.raw(), nullptr);
  ASSERT_NE(command_as_recorder.raw(), nullptr);

  std::string error;
  std::thread agent([&] {
    try {
      runtime::runAgent(s, o, 0);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  // As the simulator does: both sides of every match made, and the agent ready.
  ASSERT_TRUE(
      dds::test::waitUntil([&] { return state.matched() >= 1 && ready.waitForData(0.01); }, 20))
      << "agent 1 never ready";
  msg::AgentStateMsg bad;
  bad.tip().pose().orientation().w(1.0);
  bad.joints().joint_count(3);
  bad.joints().position()[1] = std::nan("");  // q2 is not a number
  state.write(bad);
  agent.join();
  EXPECT_NE(error.find("agent 1: state at step 0"), std::string::npos) << error;
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  msg::JointTorqueCommandMsg c;
  EXPECT_NE(command.take(c), dds::TakeStatus::kTaken)
      << "a command was computed from the bad sample";
}

}  // namespace
}  // namespace coop
