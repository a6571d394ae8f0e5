#include "coop/core/run/closed_loop.hpp"

namespace coop {

ClosedLoop::ClosedLoop(const Scenario& scenario)
    : scenario_(scenario),
      total_steps_(coop::totalSteps(scenario)),
      nominal_arm_(scenario.arm.parameters),
      graph_(scenario.adjacency, scenario.leader),
      plant_(scenario) {
  for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
    agents_.emplace_back(scenario, nominal_arm_, graph_, i);
  }
  holds_.assign(agents_.size(),
                CommandHold(static_cast<std::uint64_t>(scenario.realtime.stale_periods)));
  torques_.assign(agents_.size(), Vec3::Zero());
  outgoing_.resize(agents_.size());
}

void ClosedLoop::step() noexcept {
  const double t = time();
  plant_.beginStep(steps_);
  StepRecord& record = plant_.record();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentMeasurement& m = plant_.measurement(i);
    holds_[i].accept(
        steps_, agents_[i]
                    .step(t, m, plant_.desiredObject(), plant_.externalWrench(i), record.agents[i])
                    .joint_torque);
    holds_[i].torqueFor(steps_, plant_.safeTorque(i), torques_[i]);
    outgoing_[i] = agents_[i].outgoing(m);
  }
  // Sent at t, read from step k + 1 on (after the channel's delay), as over a network.
  for (AgentSide& receiver : agents_) {
    for (std::size_t from : receiver.neighbours()) {
      if (!receiver.receive(from, t, outgoing_[from])) {
        ++dropped_samples_;
      }
    }
  }
  plant_.endStep(torques_);
  ++steps_;
}

}  // namespace coop
