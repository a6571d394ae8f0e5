#pragma once
// What the recorder node is in either mode: its endpoints and the run folder, and the step both
// drivers run. Each step's record is composed the way the in-process loop does (loop_sides.hpp)
// from one sample, the plant status, which carries each agent's command of the step as the
// simulator held it: one topic a period wakes the recorder. The drivers
// (recorder_lockstep.hpp, recorder_realtime.hpp) decide which status is step k's.

#include <cstdint>
#include <memory>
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
#include "coop/runtime/options.hpp"
#include "coop/runtime/scheduling.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

/// The recorder's constant parts, its endpoints and the run folder's writer. Members are the
/// drivers' to use.
class RecorderStep {
 public:
  using StatusReader = dds::Reader<msg::PlantStatusMsgPubSubType>;

  /// Real-time scheduling, participant and endpoints; throws RuntimeError / ProfileError.
  RecorderStep(const Scenario& s, const Options& o);

  /// Discovery and the ready handshake: returns when the simulator is there.
  void connect();
  /// Opens the run folder's files; throws RunRecorder's errors (the folder cannot be written).
  void open();
  /// Step k's row, from its plant status; throws when the row cannot be written (disk full).
  void record(const codec::PlantStatus& plant, std::size_t k);
  /// Step k is recorded: said on the progress topic.
  void sayProgress(std::size_t k) noexcept;

  const Scenario& s;
  const Options o;
  const std::size_t n;      // the team's size
  const std::size_t total;  // the run's steps
  Topology topology;
  NodeScheduling scheduling;
  dds::Participant participant;
  NodeEndpoints endpoints;
  StatusReader status;
  dds::Writer<msg::RecorderProgressMsgPubSubType> progress;
  dds::Writer<msg::RecorderProgressMsgPubSubType> ready;

  std::unique_ptr<RunRecorder> recorder;
  std::size_t written = 0;
  std::uint64_t stale_commands = 0;  // agent-steps the simulator ran on the safe torque
  std::uint64_t rejected = 0;        // real time: samples the codec refused

 private:
  std::vector<GraspGeometry> grasps_;
  StepRecord record_;
  msg::RecorderProgressMsg progress_msg_;
};

}  // namespace coop::runtime
