#pragma once
// The one codec between the IDL types (coop::msg) and the core's types. Encoding cannot fail;
// decoding checks what came off the wire (counts within their bounds, every number finite,
// unit quaternions) and says why it refused a sample. No DDS here: it is tested without it.
// Quaternions: the core's Eigen (w, x, y, z) becomes the ROS-shaped msg::Quaternion (x, y, z, w).

#include <array>
#include <cstdint>
#include <vector>

#include "coop/core/control/agent_controller.hpp"
#include "coop/core/math/types.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/msg/agent.h"
#include "coop/msg/geometry.h"
#include "coop/msg/header.h"
#include "coop/msg/object.h"
#include "coop/msg/plant.h"

namespace coop::runtime::codec {

/// Why a sample was refused.
enum class Decoded {
  kOk,
  kNonFinite,   // a number is NaN or infinite, or a quaternion is not of unit length
  kMalformed,   // a count or an enumeration is out of its range
  kOutOfRange,  // well formed, but not of this run: a step beyond it, another agent's id
};
const char* describe(Decoded d) noexcept;

/// JointTorqueCommandMsg.status on the wire.
enum class WireStatus : std::uint32_t {
  kOk = 0,
  kSingular = 1,  // J singular: gravity compensation only
  kStale = 2,     // the agent had no fresh state: its safe action
};
WireStatus toWire(AgentStepStatus s) noexcept;
AgentStepStatus fromWire(WireStatus s) noexcept;

// ---- geometry ------------------------------------------------------------------------------
void encode(const Vec3& v, msg::Vector3& m) noexcept;
Vec3 decode(const msg::Vector3& m) noexcept;
void encode(const CartesianState& s, msg::CartesianState& m) noexcept;
CartesianState decode(const msg::CartesianState& m) noexcept;
void encode(const Wrench& h, msg::Wrench& m) noexcept;
Wrench decode(const msg::Wrench& m) noexcept;
/// Seconds to the builtin_interfaces Time shape, and back.
void encode(double seconds, msg::Time& m) noexcept;
double decode(const msg::Time& m) noexcept;
/// Every number finite and the orientation a unit quaternion.
bool isFinite(const CartesianState& s) noexcept;

// ---- headers ---------------------------------------------------------------------------------
/// Agent id, step, simulated time, frame and the wall-clock stamp of now (CLOCK_REALTIME, one
/// clock per host: the receiver's age check needs no clock sync on one machine).
void stamp(msg::Header& h, std::size_t agent_id, std::uint64_t step, double sim_time_s,
           msg::FrameKind frame) noexcept;
/// Now minus the header's wall stamp [us].
double ageUs(const msg::Header& h) noexcept;
/// The header's place in the run: written by agent `agent_id` (0-based; 0 on the simulator's
/// shared topics) for a step below `steps`. kOutOfRange otherwise. The real-time nodes check it
/// after decoding; lockstep checks each step number against the one it awaits.
Decoded checkOrigin(const msg::Header& h, std::size_t agent_id, std::uint64_t steps) noexcept;
/// Real time: a taken sample is kept when it decoded and is of this run (checkOrigin); a
/// refused one is counted on its reader (per topic) and in `rejected` (per node). The decoding
/// went to a scratch value, so the newest good sample stays.
template <typename Reader>
bool keepTaken(Reader& reader, Decoded decoded, const msg::Header& h, std::size_t sender,
               std::uint64_t steps, std::uint64_t& rejected) noexcept {
  const bool ok = decoded == Decoded::kOk && checkOrigin(h, sender, steps) == Decoded::kOk;
  if (!ok) {
    reader.countRejected();
    ++rejected;
  }
  return ok;
}

// ---- messages --------------------------------------------------------------------------------
/// The simulator's word on each agent, carried in every state sample: per agent 0 present,
/// 1 silent, 2 liveliness lost, 3 unmatched (runtime::LossSign's values).
struct TeamLoss {
  std::uint32_t count = 0;
  std::array<std::uint32_t, msg::MAX_AGENTS> code{};
};
constexpr std::uint32_t kLossCodes = 4;

/// What an agent takes from its state sample each period.
struct AgentInputs {
  AgentMeasurement measurement;
  Wrench wrench = Wrench::Zero();  // h_e,i at the tip
  bool desired_given = false;      // the sample carries the leader's desired object
  CartesianState desired_object;   // when given
};

/// `desired_object`: the leader's desired object for an agent that hears the leader, nullptr
/// for one that does not.
void encodeState(const AgentMeasurement& m, const JointValues& applied_torque,
                 const Wrench& tip_wrench, const CartesianState* desired_object,
                 const TeamLoss& team, msg::AgentStateMsg& out) noexcept;
/// Joint vectors on the wire: a sample carries joint_count entries. A destination that its owner
/// has sized to the run's arm (inputsFor, commandFor, PlantStatus) takes that count only, so a
/// sample of another arm kind is kMalformed; an unsized one takes the sample's, up to MAX_JOINTS.
///
/// The measurement, the tip's wrench and the desired object when given (kMalformed for a flag
/// other than 0 or 1); the team's losses are checked (kMalformed past MAX_AGENTS or a code
/// past 3) and read with decodeTeamLoss.
Decoded decodeState(const msg::AgentStateMsg& in, AgentInputs& in_values) noexcept;
/// The measurement alone, checked as decodeState checks it.
Decoded decodeMeasurement(const msg::AgentStateMsg& in, AgentMeasurement& m) noexcept;
void decodeTeamLoss(const msg::AgentStateMsg& in, TeamLoss& team) noexcept;

void encodeWrench(const Wrench& h, msg::ExternalWrenchMsg& out) noexcept;
Decoded decodeWrench(const msg::ExternalWrenchMsg& in, Wrench& h) noexcept;

void encodeObject(const CartesianState& s, msg::ObjectStateKind kind,
                  msg::ObjectStateMsg& out) noexcept;
Decoded decodeObject(const msg::ObjectStateMsg& in, CartesianState& s) noexcept;

void encodeReference(const NeighbourSample& s, msg::ReferenceStateMsg& out) noexcept;
Decoded decodeReference(const msg::ReferenceStateMsg& in, NeighbourSample& s) noexcept;

/// An agent's joint-torque command as the simulator and the recorder see it.
struct Command {
  JointValues torque;  // one per joint of the arm
  std::uint64_t for_step = 0;
  AgentStepStatus status = AgentStepStatus::kOk;
  Vec3 reference_position = Vec3::Zero();  // the step's admittance reference [m, world]
};
void encodeCommand(const Command& c, std::size_t agent, msg::JointTorqueCommandMsg& out) noexcept;
Decoded decodeCommand(const msg::JointTorqueCommandMsg& in, Command& c) noexcept;

/// Destinations for a run whose arms have `joints` joints.
AgentInputs inputsFor(int joints);
Command commandFor(int joints);

/// Step k's record as the simulator knows it: the plant's part, and each agent's command it
/// held (torque, status and reference position in the agent records); which agents' commands
/// were stale (1) that step, and which agents it has taken a command of (1) by then.
struct PlantStatus {
  /// For `agents` arms of `joints` joints each: the joint count the decoder takes.
  explicit PlantStatus(std::size_t agents = 0, int joints = 0)
      : stale(agents, 0), command_given(agents, 0) {
    record.agents.resize(agents);
    for (AgentRecord& a : record.agents) {
      a.torque_applied.setZero(joints);
      a.torque_commanded.setZero(joints);
    }
  }
  StepRecord record;
  std::vector<std::uint8_t> stale;
  std::vector<std::uint8_t> command_given;
};
void encodePlantStatus(const PlantStatus& p, msg::PlantStatusMsg& out) noexcept;
/// Fills `p.record` but for the agents' desired states; the agent count must be p's.
Decoded decodePlantStatus(const msg::PlantStatusMsg& in, PlantStatus& p) noexcept;

}  // namespace coop::runtime::codec
