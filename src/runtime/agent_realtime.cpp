#include "coop/runtime/agent_realtime.hpp"

#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coop/core/run/agent_fault.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/state_schedule.hpp"

namespace coop::runtime {

AgentRealTime::AgentRealTime(AgentStep& step)
    : a_(step),
      jitter_(step.total),
      compute_(step.total),
      // One per sample a neighbour sends, for each neighbour; nothing without an injected delay.
      injected_hold_ms_(step.s.realtime.injected_delay.mean_s > 0.0 ? step.total * step.n : 0) {
  const Scenario& s = a_.s;
  state_in_ = codec::inputsFor(s.jointCount());
  measurement_ = state_in_.measurement;  // at rest until a state comes
  const DelaySpec& extra = s.realtime.injected_delay;
  if (extra.mean_s > 0.0) {
    // Room for every sample in flight at the longest delay, and a margin for bursts.
    const auto capacity = static_cast<std::size_t>(
        std::ceil(1.5 * (extra.mean_s + extra.amplitude_s) * s.control_rate_hz) + 16.0);
    for (std::size_t j : a_.side.neighbours()) {
      injected_.emplace_back(extra, j * a_.n + a_.i, capacity);
    }
    released_.assign(a_.neighbours.size(), -1);
  }
  // Without states for this long the safe action goes out; the simulator counts as lost after
  // that much silence once its lease lapsed, or after the step timeout whatever it says.
  stale_s_ = static_cast<double>(s.realtime.stale_periods * s.realtime.sensor_period_steps) *
             s.controlPeriod();
  simulator_ = PeerWatch({a_.o.step_timeout_s, stale_s_});
  prepareAgentWatch();
  origin_s_ = dds::monotonicSeconds();
}

// A watch of every other agent, fed from the states; it exists before any fault.
void AgentRealTime::prepareAgentWatch() {
  agents_watched_.assign(a_.n, WatchedAgent{});
  a_.rejoin.steps = std::llround(AgentFault{}.rejoin_ramp_s * a_.s.control_rate_hz);
  if (const AgentFault* f = faultOf(a_.s.faults, a_.i)) {
    // Started again to rejoin, the agent is past its fault.
    own_fault_step_ =
        a_.o.rejoin ? -1 : static_cast<std::int64_t>(firstStepAtOrAfter(a_.s, f->time_s));
    a_.rejoin.steps = std::llround(f->rejoin_ramp_s * a_.s.control_rate_hz);
  }
}

// A sample is used when the codec takes it and it is of this run (its sender's id, a step
// within the run); otherwise it is counted, per topic, and the last good value kept.
template <typename Reader>
bool AgentRealTime::accepted(Reader& reader, codec::Decoded decoded, const msg::Header& h,
                             std::size_t sender) noexcept {
  return codec::keepTaken(reader, decoded, h, sender, a_.total, rejected_);
}

// The newest neighbour references.
void AgentRealTime::drainSideInputs() noexcept {
  NeighbourSample sample;
  const double now_s = dds::monotonicSeconds() - origin_s_;
  for (std::size_t c = 0; c < a_.neighbours.size(); ++c) {
    while (a_.neighbours[c].take(neighbour_msg_) == dds::TakeStatus::kTaken) {
      if (!accepted(a_.neighbours[c], codec::decodeReference(neighbour_msg_, sample),
                    neighbour_msg_.header(), a_.side.neighbours()[c])) {
        continue;
      }
      const auto step = static_cast<std::int64_t>(neighbour_msg_.header().sequence());
      if (injected_.empty()) {
        a_.side.receive(a_.side.neighbours()[c], stepTime(a_.s, static_cast<std::size_t>(step)),
                        sample);
      } else {
        injected_overflow_ += injected_[c].send(now_s, {sample, step, now_s}) ? 0 : 1;
      }
    }
    releaseInjected(c, now_s);
  }
}

// The newest neighbour sample whose injected delay has passed, once (the controller uses the
// newest sample that has arrived, as with communication_delay).
void AgentRealTime::releaseInjected(std::size_t c, double now_s) noexcept {
  if (injected_.empty()) {
    return;
  }
  const HeldReference* arrived = injected_[c].receive(now_s);
  if (arrived != nullptr && arrived->step > released_[c]) {
    released_[c] = arrived->step;
    injected_hold_ms_.add(1e3 * (now_s - arrived->received_s));
    a_.side.receive(a_.side.neighbours()[c],
                    stepTime(a_.s, static_cast<std::size_t>(arrived->step)), arrived->sample);
  }
}

// Every other agent judged once a period from the simulator's word in the newest state (its
// watch of their commands): one found lost no longer carries in this agent's load share and its
// link follows the agent-loss rule; reported present again, it is back.
void AgentRealTime::watchAgents(std::uint64_t k) noexcept {
  for (std::size_t j = 0; j < agents_watched_.size() && j < team_loss_.count; ++j) {
    if (j == a_.i) {
      continue;
    }
    WatchedAgent& w = agents_watched_[j];
    const PeerChange change = w.watch.update(static_cast<LossSign>(team_loss_.code[j]));
    w.record.note(change, static_cast<std::int64_t>(k), w.watch.sign());
    if (change == PeerChange::kLost) {
      a_.side.agentLost(j, a_.s.faults.rule);
    } else if (change == PeerChange::kBack) {
      // The share comes back over the rejoining agent's own ramp (RejoinRamp).
      const AgentFault* fault = faultOf(a_.s.faults, j);
      a_.side.agentBack(j, a_.s.faults.rule,
                        fault != nullptr ? fault->rejoin_ramp_s : AgentFault{}.rejoin_ramp_s);
    }
  }
}

// The scenario's fault for this agent: the process dies as `kill -9` would end it, with no
// goodbye on the wire, so the others find the loss as they would a real one.
void AgentRealTime::dieOnItsFault(std::uint64_t k) noexcept {
  if (own_fault_step_ < 0 || static_cast<std::int64_t>(k) < own_fault_step_) {
    return;
  }
  std::fprintf(stderr, "%s: killed at step %llu (t=%.3f s), as the scenario's faults declare\n",
               a_.me.c_str(), static_cast<unsigned long long>(k), stepTime(a_.s, k));
  std::fflush(stderr);
  raise(SIGKILL);
}

nlohmann::json AgentRealTime::agentLossReport() const {
  nlohmann::json lost = nlohmann::json::array();
  for (std::size_t j = 0; j < agents_watched_.size(); ++j) {
    const WatchedAgent& w = agents_watched_[j];
    if (w.record.lost_step >= 0) {
      nlohmann::json entry = lossReport(
          w.record, w.watch, stepTime(a_.s, static_cast<std::size_t>(w.record.lost_step)));
      entry["agent"] = j + 1;
      lost.push_back(std::move(entry));
    }
  }
  return lost;
}

// Takes states until one of step k or later is in, blocking until `until_s` at most; true
// when the newest state taken is new.
bool AgentRealTime::awaitState(std::uint64_t k, double until_s) noexcept {
  codec::AgentInputs& in = state_in_;
  for (;;) {
    while (a_.state.take(state_msg_) == dds::TakeStatus::kTaken) {
      const double now = dds::monotonicSeconds();
      if (!accepted(a_.state, codec::decodeState(state_msg_, in), state_msg_.header(), a_.i)) {
        continue;
      }
      if (state_msg_.agent_count() != a_.n) {  // another team's word on its agents
        a_.state.countRejected();
        ++rejected_;
        continue;
      }
      if (!stateInRange(state_msg_.header(), now)) {
        ++states_ahead_;
        continue;
      }
      keepState(in, now);
    }
    if (newest_state_ >= static_cast<std::int64_t>(k)) {
      return true;
    }
    const double left = until_s - dds::monotonicSeconds();
    if (left <= 0.0 || !a_.state.waitForData(left)) {
      return newest_state_ > handled_;
    }
  }
}

// A state taken and kept: the step's inputs, and the simulator's schedule, which is the
// earliest publication less its step's time.
void AgentRealTime::keepState(const codec::AgentInputs& in, double now_s) noexcept {
  simulator_.heard(now_s);
  a_.state_latency.add(codec::ageUs(state_msg_.header()));
  measurement_ = in.measurement;
  a_.wrench = in.wrench;
  a_.desired_object = in.desired_given ? in.desired_object : a_.desired_object;
  codec::decodeTeamLoss(state_msg_, team_loss_);
  newest_state_ = static_cast<std::int64_t>(state_msg_.header().sequence());
  newest_published_s_ = codec::decode(state_msg_.header().wall_stamp());
  const double step0 = dds::monotonicOfWallClock(newest_published_s_) -
                       static_cast<double>(newest_state_) * a_.s.controlPeriod();
  schedule_moved_ = schedule_moved_ || step0 < step0_s_;
  step0_s_ = std::min(step0_s_, step0);
}

// A state more than the stale limit ahead of this agent's period, and ahead of the
// simulator's schedule, is set aside (state_schedule.hpp): one from a rogue writer would end the
// agent's run early or move its schedule. After the stale limit without a state it is taken.
bool AgentRealTime::stateInRange(const msg::Header& h, double now_s) const noexcept {
  if (newest_state_ < 0) {
    return true;  // the first state sets the schedule
  }
  const auto stale_steps = static_cast<std::uint64_t>(a_.s.realtime.stale_periods) *
                           static_cast<std::uint64_t>(a_.s.realtime.sensor_period_steps);
  const double published_s = dds::monotonicOfWallClock(codec::decode(h.wall_stamp()));
  return runtime::stateInRange(h.sequence(), published_s, period_,
                               {step0_s_, a_.s.controlPeriod(), stale_steps},
                               now_s - simulator_.lastHeardS());
}

// The simulator is lost (peer_watch.hpp) unless the run is at its end anyway: then its last
// states are what stopped.
bool AgentRealTime::simulatorLost(std::uint64_t k) noexcept {
  simulator_.update(dds::monotonicSeconds(), a_.state.liveness());
  const auto stale_steps = static_cast<std::uint64_t>(stale_s_ / a_.s.controlPeriod());
  return simulator_.lost() && k + stale_steps + 1 < a_.total;
}

std::string AgentRealTime::describeSimulatorLoss() const {
  const double quiet_ms = 1e3 * (simulator_.lostAtS() - simulator_.lastHeardS());
  const dds::WriterLiveness w = a_.state.liveness();
  char text[400];
  std::snprintf(text, sizeof text,
                "%s: simulator lost (%s): no state since t=%.3f s (step %lld), %.1f ms before "
                "the loss was found; its safe action was sent for %llu periods, %llu states were "
                "set aside as ahead of the schedule (state writers: %d matched, %d alive, %d "
                "not alive)",
                a_.me.c_str(), describe(simulator_.sign()),
                stepTime(a_.s, static_cast<std::size_t>(std::max<std::int64_t>(newest_state_, 0))),
                static_cast<long long>(newest_state_), quiet_ms,
                static_cast<unsigned long long>(safe_periods_),
                static_cast<unsigned long long>(states_ahead_), w.matched, w.alive, w.not_alive);
  return text;
}

// Gravity compensation for the arm, counted.
void AgentRealTime::sendSafeAction(std::uint64_t k) noexcept {
  ++safe_periods_;
  a_.publish(k, measurement_, a_.side.safeAction(measurement_, a_.record), AgentStepStatus::kStale);
}

// A sensor rate below the control rate: the simulator publishes every `stride` steps, and
// every step is computed from the newest sample held, until it is stale_periods sensor periods
// old; then the safe action.
void AgentRealTime::heldSamplePeriod(std::uint64_t k, double wait_until_s) noexcept {
  const auto stride = static_cast<std::uint64_t>(a_.s.realtime.sensor_period_steps);
  const std::uint64_t due = k - k % stride;  // the step of the newest sample published by now
  awaitState(due, k == due ? wait_until_s : 0.0);
  drainSideInputs();
  const auto k_signed = static_cast<std::int64_t>(k);
  if (newest_state_ >= 0 &&
      k_signed - newest_state_ <= static_cast<std::int64_t>(stride) * a_.s.realtime.stale_periods) {
    a_.stepAndPublish(k, measurement_);
    handled_ = k_signed;
    answered_in_period_ += newest_state_ >= static_cast<std::int64_t>(due) ? 1 : 0;
    late_states_ += newest_state_ < static_cast<std::int64_t>(due) ? 1 : 0;
  } else if (handled_ >= 0) {
    sendSafeAction(k);
  }
}

// Period k: the state of step k is computed in step k; with no fresh state for stale_periods
// periods the arm gets gravity compensation (the safe action), which is counted.
void AgentRealTime::period(std::uint64_t k, double wait_until_s) noexcept {
  const double woke = dds::monotonicSeconds();
  period_ = k;
  if (a_.s.realtime.sensor_period_steps > 1) {
    heldSamplePeriod(k, wait_until_s);
    recordPeriod(woke);
    return;
  }
  const bool fresh = awaitState(k, wait_until_s);
  drainSideInputs();  // published before the state: in by now
  if (fresh && newest_state_ > handled_) {
    const auto step = static_cast<std::uint64_t>(newest_state_);
    a_.stepAndPublish(step, measurement_);
    handled_ = newest_state_;
    since_state_ = 0;
    answered_in_period_ += step == k ? 1 : 0;
    late_states_ += step < k ? 1 : 0;
  } else if (++since_state_ > static_cast<std::uint64_t>(a_.s.realtime.stale_periods) &&
             handled_ >= 0) {
    sendSafeAction(k);
  }
  recordPeriod(woke);
}

void AgentRealTime::recordPeriod(double woke_s) noexcept {
  const double busy = dds::monotonicSeconds() - woke_s;
  compute_.add(1e6 * busy);
  overruns_ += busy > a_.s.controlPeriod() ? 1 : 0;
}

// A periodic thread on the simulator's schedule: step k's period starts agent_phase after the
// simulator published step k, found as the earliest (publication - k dt) of the states seen.
// A phase from one arrival would keep its lateness for the whole run (the first writes and
// deliveries are slow by up to milliseconds). One wall clock serves on one host; across hosts
// it assumes synchronized clocks, and the wait for a late state covers a small offset. The run
// ends with the simulator's last step, whatever was lost on the way.
nlohmann::json AgentRealTime::run() {
  if (!awaitState(0, dds::monotonicSeconds() + a_.o.discovery_timeout_s)) {
    throw RuntimeError(a_.me + ": no state from the simulator");
  }
  const double dt = a_.s.controlPeriod();
  const double phase = a_.s.realtime.agent_phase * dt;
  const auto first = static_cast<std::uint64_t>(newest_state_);
  if (a_.o.rejoin) {
    // Joining a running carry: the reference starts where the arm's grasp point is now, so the
    // tracking error starts at zero rather than at the run's initial pose.
    a_.side.resetReference(measurement_.tip);
    a_.rejoin.first_step = newest_state_;
    std::fprintf(stderr, "%s: rejoined the run at step %llu (t=%.3f s)\n", a_.me.c_str(),
                 static_cast<unsigned long long>(first), stepTime(a_.s, first));
  }
  dds::PeriodicTimer timer(dt, dds::monotonicAt(step0_s_ + phase));
  timer.seek(first);
  const double window = (a_.s.realtime.answer_window - a_.s.realtime.agent_phase) * dt;
  const auto total = static_cast<std::int64_t>(a_.total);
  for (std::uint64_t k = first; k < a_.total && handled_ + 1 < total; ++k) {
    if (a_.o.stopRequested()) {
      throw RuntimeError(a_.me + ": stopped");
    }
    dieOnItsFault(k);
    if (simulatorLost(k)) {
      throw RuntimeError(describeSimulatorLoss());
    }
    if (schedule_moved_) {
      timer.rebase(dds::monotonicAt(step0_s_ + phase));
      schedule_moved_ = false;
    }
    jitter_.add(1e6 * timer.waitNext());
    period(k, timer.currentDeadline() + window);
    watchAgents(k);
    if (!a_.fault.empty()) {  // a torque that is not finite: stopped, not sent
      throw RuntimeError(a_.fault);
    }
  }
  return report();
}

nlohmann::json AgentRealTime::report() const {
  nlohmann::json stats{
      {"wake_up_jitter_us", jitter_.summary()},
      {"compute_us", compute_.summary()},
      {"overruns", overruns_},
      {"safe_action_periods", safe_periods_},
      {"answered_in_period", answered_in_period_},
      {"late_states", late_states_},
      {"samples_rejected", rejected_},
      {"states_ahead", states_ahead_},
      {"agents_lost", agentLossReport()},
      {"losses_found_by", std::string("the simulator's word in each state (its rule: ") +
                              lossRuleText(a_.participant) + ")"},
      {"rejoined_at_step", a_.rejoin.first_step},
      {"injected_delay_overflow", injected_overflow_},
      {"injected_delay_held_ms", injected_hold_ms_.summary()},
      {"state_deadline_missed", a_.state.deadlineMissed()}};
  stats.update(a_.scheduling.report());
  return stats;
}

}  // namespace coop::runtime
