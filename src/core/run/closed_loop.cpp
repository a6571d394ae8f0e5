#include "coop/core/run/closed_loop.hpp"

namespace coop {

ClosedLoop::ClosedLoop(const Scenario& scenario, RunFaults faults)
    : scenario_(scenario),
      total_steps_(coop::totalSteps(scenario)),
      graph_(scenario.adjacency, scenario.leader),
      plant_(scenario) {
  for (std::size_t i = 0; i < scenario.agentCount(); ++i) {
    agents_.emplace_back(scenario, graph_, i);
  }
  holds_.assign(agents_.size(),
                CommandHold(static_cast<std::uint64_t>(scenario.realtime.stale_periods)));
  torques_.assign(agents_.size(), JointValues::Zero(scenario.jointCount()));
  outgoing_.resize(agents_.size());
  validateFaults(faults, scenario);
  rule_ = faults.rule;
  for (const AgentFault& f : faults.lost_agents) {
    faults_.push_back({f, firstStepAtOrAfter(scenario, f.time_s),
                       firstStepAtOrAfter(scenario, f.time_s + f.detection_delay_s)});
  }
  lost_.assign(agents_.size(), 0);
}

void ClosedLoop::applyFaults() noexcept {
  for (const ScheduledFault& f : faults_) {
    if (f.loss_step == steps_) {
      lost_[f.fault.agent] = 1;
      if (f.fault.variant == AgentFault::Variant::kRelease) {
        plant_.releaseGrasp(f.fault.agent);
      }
    }
  }
  for (const ScheduledFault& f : faults_) {
    if (f.detection_step == steps_) {
      for (std::size_t k = 0; k < agents_.size(); ++k) {
        if (lost_[k] == 0) {
          agents_[k].agentLost(f.fault.agent, rule_);
        }
      }
    }
  }
}

void ClosedLoop::step() noexcept {
  const double t = time();
  applyFaults();
  plant_.beginStep(steps_);
  StepRecord& record = plant_.record();
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentMeasurement& m = plant_.measurement(i);
    if (lost_[i] != 0) {
      // No command comes: the arm gets the held one, then the safe torque, as over a network.
      const CommandHold::Source source =
          holds_[i].torqueFor(steps_, plant_.safeTorque(i), torques_[i]);
      record.agents[i].simulator_safe_torque = source == CommandHold::Source::kSafe;
      recordAgentCommand(agents_[i].controller().referenceWorld(), torques_[i],
                         AgentStepStatus::kStale, record.agents[i]);
      continue;
    }
    holds_[i].accept(
        steps_, agents_[i]
                    .step(t, m, plant_.desiredObject(), plant_.externalWrench(i), record.agents[i])
                    .joint_torque);
    const CommandHold::Source source =
        holds_[i].torqueFor(steps_, plant_.safeTorque(i), torques_[i]);
    record.agents[i].simulator_safe_torque = source == CommandHold::Source::kSafe;
    outgoing_[i] = agents_[i].outgoing(m);
  }
  // Sent at t, read from step k + 1 on (after the channel's delay), as over a network.
  for (AgentSide& receiver : agents_) {
    for (std::size_t from : receiver.neighbours()) {
      if (lost_[from] != 0) {
        continue;  // a lost agent sends nothing
      }
      if (!receiver.receive(from, t, outgoing_[from])) {
        ++dropped_samples_;
      }
    }
  }
  plant_.endStep(torques_);
  ++steps_;
}

}  // namespace coop
