#pragma once
// The recorder node: a run into the run folder of the in-process run. It composes each step's
// record the way the in-process loop does (loop_sides.hpp) from one sample, the plant status,
// which carries each agent's command of the step as the simulator held it: one topic a period
// wakes it.

#include <atomic>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/run/loop_sides.hpp"
#include "coop/core/run/run_recorder.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/endpoints.hpp"
#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/scheduling.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

class RecorderNode {
 public:
  RecorderNode(const Scenario& s, const Options& o);
  void connect();
  /// Records every step and writes the run folder; returns its summary.
  nlohmann::json run();

 private:
  using StatusReader = dds::Reader<msg::PlantStatusMsgPubSubType>;

  /// Step k's record from its plant status.
  void compose(const codec::PlantStatus& plant, std::size_t k) noexcept;
  void write();

  // Lockstep.
  Advance lockstepAdvance() noexcept;
  std::string lockstepMissing() const;
  void runLockstep();

  // Real time.
  bool everyCommandGiven() const noexcept;
  void runRealTime();

  const Scenario& s_;
  Options o_;
  std::size_t n_;
  Topology topology_;
  NodeScheduling scheduling_;
  dds::Participant participant_;
  NodeEndpoints endpoints_;
  StatusReader status_;
  dds::Writer<msg::RecorderProgressMsgPubSubType> progress_;
  dds::Writer<msg::RecorderProgressMsgPubSubType> ready_;

  std::vector<GraspGeometry> grasps_;
  std::size_t total_;
  std::unique_ptr<RunRecorder> recorder_;
  StepRecord record_;
  msg::RecorderProgressMsg progress_msg_;
  std::size_t written_ = 0;
  std::uint64_t stale_commands_ = 0;  // agent-steps the simulator ran on the safe torque
  std::uint64_t rejected_ = 0;        // real time: samples the codec refused

  // Lockstep.
  LockstepInbox<StatusReader, codec::PlantStatus> status_inbox_;
  std::atomic<std::size_t> next_{0};
  std::uint64_t progress_stride_ = 1;
  std::string fault_;

  // Real time.
  msg::PlantStatusMsg status_msg_;
  codec::PlantStatus plant_status_;
  std::size_t next_heartbeat_ = 0;  // real time: the next step to write progress at
};

}  // namespace coop::runtime
