#pragma once
// What an agent node is in either mode: its arm's controller (admittance, load distribution,
// NTSM) between its endpoints, and the step that turns one measurement into the period's
// reference and command. The drivers (agent_lockstep.hpp, agent_realtime.hpp) decide when a
// step runs and with which inputs; this part knows nothing of time.

#include <cstdint>
#include <string>
#include <vector>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/endpoints.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/scheduling.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

/// A rejoined agent takes its share back smoothly: from the safe torque its arm had while it
/// was lost (gravity compensation) to its controller's, linearly over `steps`.
struct RejoinRamp {
  std::int64_t first_step = -1;  // the first step after rejoining; -1: never rejoined
  std::int64_t steps = 0;
  JointValues blend(std::uint64_t k, const JointValues& gravity,
                    const JointValues& torque) const noexcept;
};

/// The agent's constant parts and its endpoints, with the step both drivers run. Members are
/// the drivers' to use (as a model and its data are an algorithm's); the step is noexcept and
/// allocates nothing.
class AgentStep {
 public:
  using StateReader = dds::Reader<msg::AgentStateMsgPubSubType>;
  using NeighbourReader = dds::Reader<msg::ReferenceStateMsgPubSubType>;

  /// Agent `agent` (0-based). Throws RuntimeError when the scenario has no such agent.
  AgentStep(const Scenario& s, const Options& o, std::size_t agent);

  /// Discovery and the ready handshake.
  void connect();
  /// Step k's outputs: the reference (with the measured state) for the neighbours, while one
  /// listens, and the joint torques, with the reference's position, for the simulator.
  void publish(std::uint64_t k, const AgentMeasurement& m, const JointValues& torque,
               AgentStepStatus status) noexcept;
  /// The controller's step k from `m` and the inputs held, then publish. A torque or a
  /// reference that is not finite is not sent: `fault` names the step and the run stops on it.
  void stepAndPublish(std::uint64_t k, const AgentMeasurement& m) noexcept;
  /// Leaves last: after the readers of its command (bounded by the step timeout).
  void lingerForReaders();

  const Scenario& s;
  const Options o;
  const std::size_t i;  // this agent, 0-based
  const std::size_t n;  // the team's size
  const std::string me;
  const std::size_t total;  // the run's steps
  Topology topology;
  CommunicationGraph graph;
  AgentSide side;
  NodeScheduling scheduling;
  dds::Participant participant;
  NodeEndpoints endpoints;
  StateReader state;
  std::vector<NeighbourReader> neighbours;
  dds::Writer<msg::ReferenceStateMsgPubSubType> reference;
  dds::Writer<msg::JointTorqueCommandMsgPubSubType> command;
  dds::Writer<msg::RecorderProgressMsgPubSubType> ready;

  // The inputs the next step uses, as the drivers last set them.
  CartesianState desired_object;  // from the state, when it hears the leader
  Wrench wrench = Wrench::Zero();
  RejoinRamp rejoin;
  AgentRecord record;
  dds::SampleStats state_latency;  // state written by the simulator -> taken here [us]
  std::string fault;               // why the run stops; empty while it goes on

 private:
  msg::ReferenceStateMsg reference_msg_;
  msg::JointTorqueCommandMsg command_msg_;
};

}  // namespace coop::runtime
