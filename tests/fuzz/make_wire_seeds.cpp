// Writes the wire target's seed corpus (tests/fuzz/corpus/wire): one valid sample of each type a
// node takes, encoded by the codec and serialized by the generated type, in wire_input.hpp's
// layout. Usage: fuzz_make_wire_seeds <directory>.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "coop/middleware/fastdds_compat.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "wire_input.hpp"

namespace {

namespace codec = coop::runtime::codec;
namespace msg = coop::msg;
using coop::fuzz::WireKind;

template <typename PubSub>
void writeSeed(const std::filesystem::path& dir, const std::string& name, WireKind kind,
               std::uint8_t agent_byte, typename PubSub::type& sample) {
  PubSub type;
  coop::dds::compat::SerializedPayload payload(coop::dds::compat::serializedSize(type, sample));
  if (!coop::dds::compat::serialize(type, sample, payload)) {
    std::fprintf(stderr, "fuzz_make_wire_seeds: error: %s did not serialize\n", name.c_str());
    std::exit(1);
  }
  std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
  const char prefix[coop::fuzz::kWirePrefixBytes] = {static_cast<char>(kind),
                                                     static_cast<char>(agent_byte)};
  out.write(prefix, sizeof prefix);
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
}

coop::CartesianState movingState() {
  coop::CartesianState s;
  s.position = coop::Vec3(0.1, -0.2, 0.3);
  s.orientation = coop::Quat(0.5, 0.5, 0.5, 0.5);
  s.linear_velocity = coop::Vec3(0.01, 0.0, -0.01);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_wire_seeds <directory>\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);

  coop::AgentMeasurement m;
  m.q_rad = coop::Vec3(0.1, -0.7, 1.3);  // the run's arm: three joints
  m.qdot_rad_s = coop::Vec3(0.01, 0.02, -0.03);
  m.tip = movingState();
  msg::AgentStateMsg state;
  const coop::CartesianState desired = movingState();
  codec::encodeState(m, coop::Vec3(0.1, 0.2, 0.3), coop::Wrench::Ones(), &desired,
                     codec::TeamLoss{}, state);
  codec::stamp(state.header(), 1, 42, 0.042, msg::FRAME_WORLD);
  writeSeed<msg::AgentStateMsgPubSubType>(dir, "agent_state", WireKind::kAgentState, 0, state);

  msg::ExternalWrenchMsg wrench;
  codec::encodeWrench(coop::Wrench::Ones(), wrench);
  codec::stamp(wrench.header(), 1, 42, 0.042, msg::FRAME_WORLD);
  writeSeed<msg::ExternalWrenchMsgPubSubType>(dir, "external_wrench", WireKind::kExternalWrench, 0,
                                              wrench);

  msg::ObjectStateMsg object;
  codec::encodeObject(movingState(), msg::OBJECT_DESIRED, object);
  object.agent_count(2);
  codec::stamp(object.header(), 0, 42, 0.042, msg::FRAME_WORLD);
  writeSeed<msg::ObjectStateMsgPubSubType>(dir, "object_state", WireKind::kObjectState, 0, object);

  msg::ReferenceStateMsg reference;
  codec::encodeReference({movingState(), movingState()}, reference);
  codec::stamp(reference.header(), 2, 42, 0.042, msg::FRAME_WORLD);
  writeSeed<msg::ReferenceStateMsgPubSubType>(dir, "reference_state", WireKind::kReferenceState, 0,
                                              reference);

  msg::JointTorqueCommandMsg command;
  codec::encodeCommand({coop::Vec3(0.1, -0.1, 0.05), 42, coop::AgentStepStatus::kStale}, 1,
                       command);
  codec::stamp(command.header(), 1, 42, 0.042, msg::FRAME_AGENT_BASE);
  writeSeed<msg::JointTorqueCommandMsgPubSubType>(dir, "joint_torque_command",
                                                  WireKind::kJointTorqueCommand, 0, command);

  codec::PlantStatus plant(2);
  plant.record.object_desired = movingState();
  plant.record.object_actual = movingState();
  plant.record.agents[1].saturated_joints = 2;
  plant.stale[1] = 1;
  msg::PlantStatusMsg status;
  codec::encodePlantStatus(plant, status);
  codec::stamp(status.header(), 0, 42, 0.042, msg::FRAME_WORLD);
  writeSeed<msg::PlantStatusMsgPubSubType>(dir, "plant_status_2_agents", WireKind::kPlantStatus, 1,
                                           status);

  msg::RecorderProgressMsg progress;
  codec::stamp(progress.header(), 3, 42, 0.042, msg::FRAME_WORLD);
  writeSeed<msg::RecorderProgressMsgPubSubType>(dir, "recorder_progress",
                                                WireKind::kRecorderProgress, 0, progress);
  return 0;
}
