#pragma once
// The simulator node: the plant, the leader's desired object and the external force. In
// lockstep it ends each step when the last command arrives; in real time it steps on the clock
// and holds, then replaces, commands that come late (CommandHold: the in-process rule).

#include <atomic>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/arrival_latch.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/endpoints.hpp"
#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/peer_watch.hpp"
#include "coop/runtime/scheduling.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

class SimulatorNode {
 public:
  /// Real-time scheduling, participant and endpoints; throws RuntimeError / ProfileError.
  SimulatorNode(const Scenario& s, const Options& o);
  /// Discovery and the ready handshake: returns when every node is there.
  void connect();
  /// Runs every step in the options' mode and returns the node's statistics.
  nlohmann::json run();

 private:
  using CommandReader = dds::Reader<msg::JointTorqueCommandMsgPubSubType>;
  using CommandInbox = LockstepInbox<CommandReader, codec::Command>;

  void beginStep(std::size_t k) noexcept;
  void publishStatus(std::size_t k) noexcept;
  void finishWrites() noexcept;
  nlohmann::json latencyStats() const;

  // Lockstep.
  Advance lockstepAdvance() noexcept;
  bool takeLockstepCommands(std::uint64_t k) noexcept;
  std::string lockstepWaitingFor() const;
  nlohmann::json runLockstep();

  // Real time.
  void realTimeStep(std::size_t k, double period_start_s) noexcept;
  void collectCommands(std::uint64_t k, double answer_by_s) noexcept;
  void takeCommands(std::size_t i, std::uint64_t k, double published_s) noexcept;
  void watchPeers(std::uint64_t k) noexcept;
  nlohmann::json peerReport() const;
  nlohmann::json runRealTime();

  const Scenario& s_;
  Options o_;
  std::size_t n_;
  Topology topology_;
  NodeScheduling scheduling_;
  dds::Participant participant_;
  NodeEndpoints endpoints_;
  std::vector<dds::Writer<msg::AgentStateMsgPubSubType>> state_;
  std::vector<dds::Writer<msg::ExternalWrenchMsgPubSubType>> wrench_;
  std::vector<CommandReader> command_;
  dds::Writer<msg::ObjectStateMsgPubSubType> desired_;
  dds::Writer<msg::ObjectStateMsgPubSubType> object_;
  dds::Writer<msg::PlantStatusMsgPubSubType> status_;
  dds::Reader<msg::RecorderProgressMsgPubSubType> progress_;
  dds::Reader<msg::RecorderProgressMsgPubSubType> ready_;
  std::vector<std::uint8_t> gives_desired_;  // per agent: its state carries the desired object

  PlantSide plant_;
  std::size_t total_;
  std::vector<CommandHold> holds_;
  std::vector<Vec3> torques_;
  codec::PlantStatus plant_status_;
  msg::AgentStateMsg state_msg_;
  msg::ExternalWrenchMsg wrench_msg_;
  msg::JointTorqueCommandMsg command_msg_;
  msg::ObjectStateMsg object_msg_;
  msg::PlantStatusMsg status_msg_;
  msg::RecorderProgressMsg progress_msg_;
  double published_s_ = 0.0;  // when this step's inputs went out [s, CLOCK_MONOTONIC]

  // State written -> that agent's command taken: the round trip through DDS, the agent's
  // compute included; and command written -> taken here [us].
  std::vector<dds::SampleStats> round_trip_;
  std::vector<dds::SampleStats> command_latency_;

  // Lockstep.
  std::vector<CommandInbox> inbox_;
  std::atomic<std::uint64_t> next_{0};      // the step whose commands are awaited
  std::atomic<std::uint64_t> recorded_{0};  // steps the recorder has written
  std::uint64_t window_ = 0;
  bool started_ = false;
  std::string fault_;

  // Real time.
  dds::SampleStats jitter_;
  dds::SampleStats compute_;
  std::vector<std::uint64_t> safe_steps_;
  std::vector<std::uint64_t> in_period_;  // step k's command taken inside step k's window
  std::vector<std::uint64_t> rejected_;   // commands the codec refused (kept the last good)
  std::vector<std::uint64_t> ahead_;      // commands for a step not yet begun, dropped
  std::uint64_t overruns_ = 0;
  // Every agent's command reader counts here; shared with the readers' callbacks, which Fast DDS
  // may still call while this node is destroyed.
  std::shared_ptr<dds::ArrivalLatch> commands_arrived_ = std::make_shared<dds::ArrivalLatch>();
  // The other nodes (peer_watch.hpp): each agent by its commands, the recorder by its heartbeat
  // on the progress topic in real time. The run goes on without them; each one's losses are
  // reported (LossRecord).
  struct Watched {
    std::string node;
    PeerWatch watch;
    LossRecord record;
    std::int64_t released_step = -1;  // the release variant: when the arm let go
  };
  std::vector<Watched> agents_watched_;
  Watched recorder_watched_;
  codec::TeamLoss team_loss_;  // agents_watched_ as each state sample carries it to the agents
};

}  // namespace coop::runtime
