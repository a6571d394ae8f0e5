#pragma once
// What the simulator node is in either mode: the plant, the leader's desired object and the
// external force between the simulator's endpoints, with the two halves of a step: its inputs
// out (beginStep) and, once the torques are chosen, the plant integrated and its record out
// (endStep). The drivers (simulator_lockstep.hpp, simulator_realtime.hpp) decide when each half
// runs and which command each arm gets.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/endpoints.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/scheduling.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

/// The simulator's constant parts, its endpoints and the plant, with the step both drivers run.
/// Members are the drivers' to use; the step's halves are noexcept and allocate nothing.
class SimulatorStep {
 public:
  using CommandReader = dds::Reader<msg::JointTorqueCommandMsgPubSubType>;

  /// Real-time scheduling, participant and endpoints; throws RuntimeError / ProfileError.
  SimulatorStep(const Scenario& s, const Options& o);

  /// Discovery and the ready handshake: returns when every node is there.
  void connect();
  /// Step k begins: each agent's state goes out (at the sensor rate in real time), and the
  /// wrench and desired-object topics for a listener.
  void beginStep(std::size_t k) noexcept;
  /// Agent i's command, taken for the CommandHold rule; the newest is also what the plant
  /// status passes on to the recorder.
  void holdCommand(std::size_t i, const codec::Command& c) noexcept;
  /// Step k ends with `torques`: the plant integrated and its record published. False, with
  /// `fault` set, when the plant's state is no longer finite.
  bool endStep(std::size_t k) noexcept;
  /// The recorder leaves first, then the simulator, then the agents: waits for the readers of
  /// the status to go (not for a recorder found lost), bounded by the step timeout.
  void finishWrites(bool recorder_lost) noexcept;
  /// Round trips and one-way command latencies, per agent.
  nlohmann::json latencyStats() const;

  const Scenario& s;
  const Options o;
  const std::size_t n;      // the team's size
  const std::size_t total;  // the run's steps
  Topology topology;
  NodeScheduling scheduling;
  dds::Participant participant;
  NodeEndpoints endpoints;
  std::vector<dds::Writer<msg::AgentStateMsgPubSubType>> state;
  std::vector<dds::Writer<msg::ExternalWrenchMsgPubSubType>> wrench;
  std::vector<CommandReader> command;
  dds::Writer<msg::ObjectStateMsgPubSubType> desired;
  dds::Writer<msg::ObjectStateMsgPubSubType> object;
  dds::Writer<msg::PlantStatusMsgPubSubType> status;
  dds::Reader<msg::RecorderProgressMsgPubSubType> progress;
  dds::Reader<msg::RecorderProgressMsgPubSubType> ready;

  PlantSide plant;
  std::vector<CommandHold> holds;    // per agent: the command it has in force
  std::vector<JointValues> torques;  // this step's, chosen by the driver
  codec::PlantStatus plant_status;
  codec::TeamLoss team_loss;  // each agent's loss sign, as every state carries it
  msg::RecorderProgressMsg progress_msg;
  double published_s = 0.0;  // when this step's inputs went out [s, CLOCK_MONOTONIC]
  // State written -> that agent's command taken: the round trip through DDS, the agent's
  // compute included; and command written -> taken here [us].
  std::vector<dds::SampleStats> round_trip;
  std::vector<dds::SampleStats> command_latency;
  std::string fault;  // why the run stops; empty while it goes on

 private:
  void publishStatus(std::size_t k) noexcept;

  std::vector<std::uint8_t> gives_desired_;    // per agent: its state carries the desired object
  std::vector<codec::Command> held_commands_;  // per agent: the newest command taken
  msg::AgentStateMsg state_msg_;
  msg::ExternalWrenchMsg wrench_msg_;
  msg::ObjectStateMsg object_msg_;
  msg::PlantStatusMsg status_msg_;
};

}  // namespace coop::runtime
