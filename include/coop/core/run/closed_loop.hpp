#pragma once
// The paper's closed loop in one process: the plant side and N agent sides, the agents
// exchanging samples over the scenario's graph through their delay lines. One call to step() is
// one control period, in a fixed order, so a run is deterministic: the same scenario gives
// bit-identical numbers.

#include <cstddef>
#include <vector>

#include "coop/core/run/agent_fault.hpp"
#include "coop/core/run/loop_sides.hpp"

namespace coop {

class ClosedLoop {
 public:
  /// Throws ConfigError when the initial object pose cannot be grasped by some agent, or a
  /// fault does not fit the scenario. Without faults every agent runs to the end. The first
  /// injects the scenario's own faults; the second these instead (the fault studies).
  explicit ClosedLoop(const Scenario& scenario) : ClosedLoop(scenario, scenario.faults) {}
  ClosedLoop(const Scenario& scenario, RunFaults faults);

  /// One control period: sense, control, communicate, integrate. The record describes time t,
  /// the state before the integration.
  void step() noexcept;

  double time() const noexcept { return stepTime(scenario_, steps_); }
  std::size_t steps() const noexcept { return steps_; }
  bool done() const noexcept { return steps_ >= total_steps_; }

  /// The last step, for the run folder.
  const StepRecord& record() const noexcept { return plant_.record(); }
  const AgentRecord& agent(std::size_t i) const noexcept { return plant_.record().agents[i]; }
  std::size_t agentCount() const noexcept { return agents_.size(); }
  const CartesianState& objectActual() const noexcept { return plant_.record().object_actual; }
  const Scenario& scenario() const noexcept { return scenario_; }
  const ArmPlant& plant() const noexcept { return plant_.plant(); }
  /// Samples that did not fit in a delay line (its capacity was too small); 0 in a sound run.
  std::size_t droppedSamples() const noexcept { return dropped_samples_; }
  const AgentSide& agentSide(std::size_t i) const noexcept { return agents_[i]; }
  /// True from the step at which agent i's controller stopped.
  bool agentLost(std::size_t i) const noexcept { return lost_[i] != 0; }

 private:
  const Scenario& scenario_;
  std::size_t total_steps_;
  std::size_t steps_ = 0;
  CommunicationGraph graph_;
  PlantSide plant_;
  std::vector<AgentSide> agents_;
  std::vector<CommandHold> holds_;  // the distributed run's rule; here every command is fresh
  std::vector<JointValues> torques_;
  std::vector<NeighbourSample> outgoing_;
  std::size_t dropped_samples_ = 0;

  // Applies the faults due at the present step: losses first, then detections.
  void applyFaults() noexcept;
  struct ScheduledFault {
    AgentFault fault;
    std::size_t loss_step = 0;
    std::size_t detection_step = 0;
  };
  std::vector<ScheduledFault> faults_;
  AgentLossRule rule_;
  std::vector<std::uint8_t> lost_;  // agent i's controller has stopped
};

}  // namespace coop
