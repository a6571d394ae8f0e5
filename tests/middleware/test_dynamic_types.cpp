// The topics are readable by tools that know no generated code: a separate process
// (dynamic_subscriber, linked with Fast DDS only) learns each type through the TypeLookup
// service of the publishing participant, reads a sample as DynamicData and prints its fields,
// which must be the values published here. Without the TypeObjects (fastddsgen -typeobject) or
// the lookup server it gets no type and fails.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <future>
#include <map>
#include <sstream>
#include <string>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "loopback_support.hpp"

namespace coop::dds {
namespace {

const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";
constexpr double kSubscriberTimeout_s = 30.0;

struct SubscriberResult {
  int exit_status = -1;
  std::map<std::string, std::string> fields;  // path -> printed value; "type" -> type name
  std::string output;
};

/// Runs dynamic_subscriber on `topic` to completion and parses its "<path> <value>" lines.
SubscriberResult runSubscriber(int domain, const std::string& topic) {
  const std::string command = std::string(COOP_DYNAMIC_SUBSCRIBER) + " " + std::to_string(domain) +
                              " '" + topic + "' " + std::to_string(kSubscriberTimeout_s);
  SubscriberResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    return result;
  }
  char buffer[4096];
  std::size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) {
    result.output.append(buffer, n);
  }
  const int status = pclose(pipe);
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(result.output);
  std::string path;
  std::string value;
  while (lines >> path >> value) {
    result.fields[path] = value;
  }
  return result;
}

std::string field(const SubscriberResult& r, const std::string& path) {
  const auto it = r.fields.find(path);
  return it == r.fields.end() ? "(not printed)" : it->second;
}

/// Publishes make_sample() every 20 ms on `topic` until the subscriber process has finished.
/// The sample is made after the writer: the generated constructors register the TypeObjects
/// too, and what is tested is that the participant announces them without that help.
template <typename PubSub, typename MakeSample>
SubscriberResult publishUntilRead(const ProfileSelection& selection, const std::string& topic,
                                  MakeSample make_sample) {
  const int domain = test::testDomain();
  // The publisher announces its types' TypeInformation as `--type-information` asks
  // (Fast DDS 2.9 announces none without; docs/dynamic_types.md).
  ProfileSelection announcing = selection;
  announcing.overrides.type_information = true;
  Participant publisher(domain, announcing);
  auto writer = publisher.writer<PubSub>(topic);
  typename PubSub::type sample = make_sample();
  auto subscriber = std::async(std::launch::async, [&] { return runSubscriber(domain, topic); });
  while (subscriber.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
    writer.write(sample);
  }
  return subscriber.get();
}

msg::JointTorqueCommandMsg commandSample() {
  msg::JointTorqueCommandMsg command;
  command.header().agent_id(2);
  command.header().sequence(1234567890123ULL);
  command.joint_count(6);
  for (std::size_t j = 0; j < command.torque().size(); ++j) {
    command.torque()[j] = -3.5 + 1.25 * static_cast<double>(j);  // exact in binary
  }
  command.torque()[4] = 0.1;  // not exact: all 17 digits must survive
  command.for_sequence(987654321ULL);
  command.status(1);
  command.reference_position().y(-0.125);
  return command;
}

msg::PlantStatusMsg plantStatusSample() {
  msg::PlantStatusMsg status;
  status.header().agent_id(0);
  status.object_actual().pose().position().z(0.75);
  status.constraint_violation_m(2.5e-9);
  status.agent_count(3);
  status.agents()[2].applied_torque()[6] = -12.5;
  status.agents()[2].grasp_force().y(40.0);
  status.agents()[7].command_stale(1);
  status.agents()[1].command_given(1);
  status.agents()[1].commanded_torque()[2] = 0.5;
  return status;
}

class DynamicTypesPerSet : public ::testing::TestWithParam<const char*> {};

TEST_P(DynamicTypesPerSet, ACommandIsReadWithoutGeneratedCode) {
  const ProfileSelection selection{kProfiles, GetParam()};
  ASSERT_NO_THROW(loadProfileSet(selection));
  const SubscriberResult r = publishUntilRead<msg::JointTorqueCommandMsgPubSubType>(
      selection, test::testTopic("/agent_2/command"), commandSample);
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(field(r, "type"), "coop::msg::JointTorqueCommandMsg");
  EXPECT_EQ(field(r, "header.agent_id"), "2");
  EXPECT_EQ(field(r, "header.sequence"), "1234567890123");
  EXPECT_EQ(field(r, "joint_count"), "6");
  EXPECT_EQ(field(r, "torque[0]"), "-3.5");
  EXPECT_EQ(field(r, "torque[3]"), "0.25");
  EXPECT_EQ(field(r, "torque[4]"), "0.10000000000000001");
  EXPECT_EQ(field(r, "torque[6]"), "4");
  EXPECT_EQ(field(r, "for_sequence"), "987654321");
  EXPECT_EQ(field(r, "status"), "1");
  EXPECT_EQ(field(r, "reference_position.y"), "-0.125");
  // Every leaf, no more: the header's 8, joint_count, torque[7], for_sequence, status,
  // reference_position's 3; and "type".
  EXPECT_EQ(r.fields.size(), 22u) << r.output;
}

// The sets of the two run modes: real time (shared memory, best effort, data sharing) and
// lockstep (reliable).
INSTANTIATE_TEST_SUITE_P(RunModes, DynamicTypesPerSet,
                         ::testing::Values("shm_best_effort", "reliable"));

TEST(DynamicTypes, APlantStatusWithArraysOfStructsIsRead) {
  const ProfileSelection selection{kProfiles, "reliable"};
  ASSERT_NO_THROW(loadProfileSet(selection));
  const SubscriberResult r = publishUntilRead<msg::PlantStatusMsgPubSubType>(
      selection, test::testTopic("/status"), plantStatusSample);
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(field(r, "type"), "coop::msg::PlantStatusMsg");
  EXPECT_EQ(field(r, "object_actual.pose.position.z"), "0.75");
  EXPECT_EQ(field(r, "constraint_violation_m"), "2.5000000000000001e-09");
  EXPECT_EQ(field(r, "agent_count"), "3");
  EXPECT_EQ(field(r, "agents[2].applied_torque[6]"), "-12.5");
  EXPECT_EQ(field(r, "agents[2].grasp_force.y"), "40");
  EXPECT_EQ(field(r, "agents[7].command_stale"), "1");
  EXPECT_EQ(field(r, "agents[0].command_stale"), "0");
  EXPECT_EQ(field(r, "agents[1].command_given"), "1");
  EXPECT_EQ(field(r, "agents[1].commanded_torque[2]"), "0.5");
}

}  // namespace
}  // namespace coop::dds
