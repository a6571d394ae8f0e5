#include "coop/runtime/agent_node.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "coop/core/run/agent_fault.hpp"
#include "coop/core/run/finite_check.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/middleware_report.hpp"
#include "coop/runtime/state_schedule.hpp"

namespace coop::runtime {
namespace {

// A restarted agent takes participant id 64 + its index rather than the lowest free one, which
// is its dead predecessor's: a restarted agent that took it sometimes heard no participant at
// all (docs/faults_model.md, Known problems of the rejoin test). Fast DDS gives each domain
// room for 120 ids; the nodes of a run take 0 .. N + 1.
dds::ProfileSelection participantOf(const Scenario& s, const Options& o, std::size_t agent) {
  dds::ProfileSelection p = nodeProfiles(s, o, "agent_" + std::to_string(agent + 1));
  p.participant_id = o.rejoin ? 64 + static_cast<int>(agent) : -1;
  return p;
}

std::size_t checkedAgent(const Scenario& s, std::size_t i) {
  if (i >= s.agentCount()) {
    throw RuntimeError("agent " + std::to_string(i + 1) + " is not in the scenario (it has " +
                       std::to_string(s.agentCount()) + " agents)");
  }
  return i;
}

}  // namespace

AgentNode::AgentNode(const Scenario& s, const Options& o, std::size_t agent)
    : s_(s),
      o_(o),
      i_(checkedAgent(s, agent)),
      n_(s.agentCount()),
      me_("agent " + std::to_string(agent + 1)),
      topology_(s, o.mode, o.topic_prefix),
      graph_(s.adjacency, s.leader),
      nominal_(s.arm.parameters),
      side_(s, nominal_, graph_, agent),
      scheduling_(s, o, NodeRole::kAgent, "coop_agent " + std::to_string(agent + 1)),
      participant_(o.domain, participantOf(s, o, agent)),
      endpoints_(participant_, topology_, {Role::kAgent, agent}),
      state_(endpoints_.reader<TopicKind::kState>(Party::kTheAgent)),
      neighbours_(endpoints_.readers<TopicKind::kReference>(Party::kHearers)),
      reference_(endpoints_.writer<TopicKind::kReference>(agent)),
      command_(endpoints_.writer<TopicKind::kCommand>(agent)),
      ready_(endpoints_.writer<TopicKind::kReady>()),
      total_(totalSteps(s)),
      state_latency_(total_),
      state_inbox_(state_, codec::decodeState, me_ + ": state"),
      jitter_(total_),
      compute_(total_),
      // One per sample a neighbour sends, for each neighbour; nothing without an injected delay.
      injected_hold_ms_(o.mode == Mode::kRealTime && s.realtime.injected_delay.mean_s > 0.0
                            ? total_ * s.agentCount()
                            : 0) {
  if (topology_.readsAs({Role::kAgent, agent}, TopicKind::kReference, Party::kHearers) !=
      side_.neighbours()) {
    throw std::logic_error(me_ + ": the topology's neighbours are not the controller's");
  }
  for (std::size_t c = 0; c < neighbours_.size(); ++c) {  // neighbours_ is complete
    neighbour_inbox_.emplace_back(
        neighbours_[c], codec::decodeReference,
        me_ + ": reference of agent " + std::to_string(side_.neighbours()[c] + 1));
  }
  newest_.assign(neighbours_.size(), -1);
  const DelaySpec& extra = s.realtime.injected_delay;
  if (o.mode == Mode::kRealTime && extra.mean_s > 0.0) {
    // Room for every sample in flight at the longest delay, and a margin for bursts.
    const auto capacity = static_cast<std::size_t>(
        std::ceil(1.5 * (extra.mean_s + extra.amplitude_s) * s.control_rate_hz) + 16.0);
    for (std::size_t j : side_.neighbours()) {
      injected_.emplace_back(extra, j * n_ + agent, capacity);
    }
    released_.assign(neighbours_.size(), -1);
  }
  // Without states for this long the safe action goes out; the simulator counts as lost after
  // that much silence once its lease lapsed, or after the step timeout whatever it says.
  stale_s_ = static_cast<double>(s.realtime.stale_periods * s.realtime.sensor_period_steps) *
             s.controlPeriod();
  simulator_ = PeerWatch({o.step_timeout_s, stale_s_});
  if (o.mode == Mode::kRealTime) {
    prepareAgentWatch();
  }
  origin_s_ = dds::monotonicSeconds();
  scheduling_.participantReady();
}

// Real time: a watch of every other agent, fed from the states; it exists before any fault.
void AgentNode::prepareAgentWatch() {
  agents_watched_.assign(n_, WatchedAgent{});
  rejoin_ramp_steps_ = std::llround(AgentFault{}.rejoin_ramp_s * s_.control_rate_hz);
  if (const AgentFault* f = faultOf(s_.faults, i_)) {
    // Started again to rejoin, the agent is past its fault.
    own_fault_step_ = o_.rejoin ? -1 : static_cast<std::int64_t>(firstStepAtOrAfter(s_, f->time_s));
    rejoin_ramp_steps_ = std::llround(f->rejoin_ramp_s * s_.control_rate_hz);
  }
}

void AgentNode::connect() {
  checkMode(o_);
  waitForDiscovery(
      me_, o_, participant_, [this] { return endpoints_.matchedEverything(); },
      [this] { return endpoints_.unmatched(); });
  announceReady(
      ready_, i_ + 1, scenarioDigest(s_),
      [this](double wait_s) { return state_.waitForData(wait_s); }, me_, o_);
}

// Step k's outputs: the reference (with the measured state) for the neighbours and the
// recorder, and the joint torques for the simulator.
void AgentNode::publish(std::uint64_t k, const AgentMeasurement& m, const Vec3& torque,
                        AgentStepStatus status) noexcept {
  const double t = stepTime(s_, static_cast<std::size_t>(k));
  codec::stamp(reference_msg_.header(), i_, k, t, msg::FRAME_WORLD);
  codec::encodeReference(side_.outgoing(m), reference_msg_);
  reference_.write(reference_msg_);
  codec::stamp(command_msg_.header(), i_, k, t, msg::FRAME_AGENT_BASE);
  codec::encodeCommand({torque, k, status}, i_, command_msg_);
  command_.write(command_msg_);
}

// A torque or a reference that is not finite is not sent: the node stops on it (fault_),
// naming the step.
void AgentNode::stepAndPublish(std::uint64_t k, const AgentMeasurement& m) noexcept {
  const double t = stepTime(s_, static_cast<std::size_t>(k));
  const AgentStepOutput<3>& out = side_.step(t, m, desired_object_, wrench_value_, record_);
  NonFinite bad = nonFiniteTorque(out.joint_torque, i_);
  bad = bad ? bad : nonFiniteReference(side_.outgoing(m).reference, i_);
  if (bad) {
    fault_ = me_ + ": the run stopped at " + describeNonFinite(bad, k, t) + ", not sent";
    return;
  }
  publish(k, m, rejoinBlend(k, m, out.joint_torque), out.status);
}

// A rejoined agent takes its share back smoothly: from the safe torque its arm had while it was
// lost (gravity compensation) to its controller's, linearly over rejoin_ramp_s.
Vec3 AgentNode::rejoinBlend(std::uint64_t k, const AgentMeasurement& m,
                            const Vec3& torque) const noexcept {
  const auto since = static_cast<std::int64_t>(k) - rejoined_at_;
  if (rejoined_at_ < 0 || since >= rejoin_ramp_steps_) {
    return torque;
  }
  const double r = static_cast<double>(since) / static_cast<double>(rejoin_ramp_steps_);
  return (1.0 - r) * nominal_.gravity(m.q_rad) + r * torque;
}

// Leaves last: after the recorder and the simulator, the readers of its command (bounded by
// the step timeout). A participant that leaves while another still takes its samples can
// crash the other inside Fast DDS 2.9 (data sharing maps the writer's memory); the run's nodes
// therefore leave in the order recorder, simulator, agents.
void AgentNode::lingerForReaders() {
  command_.waitForAcknowledgments(1.0);
  reference_.waitForAcknowledgments(1.0);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(o_.step_timeout_s));
  while (command_.matched() > 0 && std::chrono::steady_clock::now() < until &&
         !o_.stopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

nlohmann::json AgentNode::run() {
  const dds::ProcessUsage usage_at_start = dds::processUsage();
  const double start_s = dds::monotonicSeconds();
  nlohmann::json stats = o_.mode == Mode::kLockstep ? runLockstep() : runRealTime();
  lingerForReaders();
  stats["agent"] = i_ + 1;
  stats["state_one_way_us"] = state_latency_.summary();
  stats["middleware"] = nodeMiddlewareReport(
      participant_, usage_at_start, dds::monotonicSeconds() - start_s, total_, o_.in_one_process);
  return stats;
}

// ---- lockstep ------------------------------------------------------------------------------

// Everything the neighbours sent up to step k - 1, as the in-process loop delivers it.
StepInput AgentNode::takeNeighbours(std::uint64_t k) noexcept {
  for (std::size_t c = 0; c < neighbour_inbox_.size(); ++c) {
    auto& inbox = neighbour_inbox_[c];
    while (k > 0 && newest_[c] < static_cast<std::int64_t>(k) - 1) {
      const auto want = static_cast<std::uint64_t>(newest_[c] + 1);
      const StepInput in = pollStep(inbox, want, fault_);
      if (in != StepInput::kReady) {
        return in;
      }
      newest_[c] = static_cast<std::int64_t>(want);
      side_.receive(side_.neighbours()[c], stepTime(s_, static_cast<std::size_t>(want)),
                    inbox.value());
      inbox.consume();
    }
  }
  return StepInput::kReady;
}

// Computes step next_ if all its inputs are there.
Advance AgentNode::lockstepAdvance() noexcept {
  const std::size_t k = next_;
  if (k >= total_) {
    return Advance::kWaiting;
  }
  const bool ready = pollStep(state_inbox_, k, fault_) == StepInput::kReady;
  if (!fault_.empty()) {
    return Advance::kFailed;
  }
  if (!ready) {
    return Advance::kWaiting;
  }
  const StepInput neighbours = takeNeighbours(k);
  if (neighbours != StepInput::kReady) {
    return fault_.empty() ? Advance::kWaiting : Advance::kFailed;
  }
  state_latency_.add(codec::ageUs(state_inbox_.message().header()));
  const codec::AgentInputs& in = state_inbox_.value();
  wrench_value_ = in.wrench;
  desired_object_ = in.desired_given ? in.desired_object : desired_object_;
  stepAndPublish(k, state_inbox_.value().measurement);
  if (!fault_.empty()) {
    return Advance::kFailed;
  }
  state_inbox_.consume();
  next_ = k + 1;
  return Advance::kStepped;
}

nlohmann::json AgentNode::runLockstep() {
  EventPump pump([this] { return lockstepAdvance(); }, [this] { return next_ >= total_; });
  state_.onData(pump.notifier());
  for (auto& r : neighbours_) {
    r.onData(pump.notifier());
  }
  pump.runUntil({[this] { return static_cast<std::uint64_t>(next_); }, [this] { return fault_; },
                 [this] {
                   // The state first: without it the simulator is what is missing (stopped or
                   // lost).
                   const std::string k = std::to_string(next_);
                   return me_ + (state_inbox_.ready()
                                     ? ": waiting for its inputs of step " + k
                                     : ": no state of step " + k + " from the simulator");
                 }},
                o_.step_timeout_s, o_.stop);
  pump.close();
  return nlohmann::json::object();
}

// ---- real time -----------------------------------------------------------------------------

// Real time: a sample is used when the codec takes it and it is of this run (its sender's id, a
// step within the run); otherwise it is counted, per topic, and the last good value kept.
template <typename Reader>
bool AgentNode::accepted(Reader& reader, codec::Decoded decoded, const msg::Header& h,
                         std::size_t sender) noexcept {
  return codec::keepTaken(reader, decoded, h, sender, total_, rejected_);
}

// The newest neighbour references.
void AgentNode::drainSideInputs() noexcept {
  NeighbourSample sample;
  const double mono_s = dds::monotonicSeconds();
  const double now_s = mono_s - origin_s_;
  for (std::size_t c = 0; c < neighbours_.size(); ++c) {
    while (neighbours_[c].take(neighbour_msg_) == dds::TakeStatus::kTaken) {
      if (!accepted(neighbours_[c], codec::decodeReference(neighbour_msg_, sample),
                    neighbour_msg_.header(), side_.neighbours()[c])) {
        continue;
      }
      const auto step = static_cast<std::int64_t>(neighbour_msg_.header().sequence());
      if (injected_.empty()) {
        side_.receive(side_.neighbours()[c], stepTime(s_, static_cast<std::size_t>(step)), sample);
      } else {
        injected_overflow_ += injected_[c].send(now_s, {sample, step, now_s}) ? 0 : 1;
      }
    }
    releaseInjected(c, now_s);
  }
}

// Every other agent judged once a period from the simulator's word in the newest state (its
// watch of their commands): one found lost no longer carries in this agent's load share and its
// link follows the agent-loss rule; reported present again, it is back.
void AgentNode::watchAgents(std::uint64_t k) noexcept {
  for (std::size_t j = 0; j < agents_watched_.size() && j < team_loss_.count; ++j) {
    if (j == i_) {
      continue;
    }
    WatchedAgent& w = agents_watched_[j];
    const PeerChange change = w.watch.update(static_cast<LossSign>(team_loss_.code[j]));
    w.record.note(change, static_cast<std::int64_t>(k), w.watch.sign());
    if (change == PeerChange::kLost) {
      side_.agentLost(j, s_.faults.rule);
    } else if (change == PeerChange::kBack) {
      // The share comes back over the rejoining agent's own ramp (rejoinBlend).
      const AgentFault* fault = faultOf(s_.faults, j);
      side_.agentBack(j, s_.faults.rule,
                      fault != nullptr ? fault->rejoin_ramp_s : AgentFault{}.rejoin_ramp_s);
    }
  }
}

// The scenario's fault for this agent: the process dies as `kill -9` would end it, with no
// goodbye on the wire, so the others find the loss as they would a real one.
void AgentNode::dieOnItsFault(std::uint64_t k) noexcept {
  if (own_fault_step_ < 0 || static_cast<std::int64_t>(k) < own_fault_step_) {
    return;
  }
  std::fprintf(stderr, "%s: killed at step %llu (t=%.3f s), as the scenario's faults declare\n",
               me_.c_str(), static_cast<unsigned long long>(k), stepTime(s_, k));
  std::fflush(stderr);
  raise(SIGKILL);
}

nlohmann::json AgentNode::agentLossReport() const {
  nlohmann::json lost = nlohmann::json::array();
  for (std::size_t j = 0; j < agents_watched_.size(); ++j) {
    const WatchedAgent& w = agents_watched_[j];
    if (w.record.lost_step >= 0) {
      nlohmann::json entry =
          lossReport(w.record, w.watch, stepTime(s_, static_cast<std::size_t>(w.record.lost_step)));
      entry["agent"] = j + 1;
      lost.push_back(std::move(entry));
    }
  }
  return lost;
}

// The newest neighbour sample whose injected delay has passed, once (the controller uses the
// newest sample that has arrived, as with communication_delay).
void AgentNode::releaseInjected(std::size_t c, double now_s) noexcept {
  if (injected_.empty()) {
    return;
  }
  const HeldReference* arrived = injected_[c].receive(now_s);
  if (arrived != nullptr && arrived->step > released_[c]) {
    released_[c] = arrived->step;
    injected_hold_ms_.add(1e3 * (now_s - arrived->received_s));
    side_.receive(side_.neighbours()[c], stepTime(s_, static_cast<std::size_t>(arrived->step)),
                  arrived->sample);
  }
}

// Takes states until one of step k or later is in, blocking until `until_s` at most; true
// when the newest state taken is new.
bool AgentNode::awaitState(std::uint64_t k, double until_s) noexcept {
  codec::AgentInputs in;
  for (;;) {
    while (state_.take(state_msg_) == dds::TakeStatus::kTaken) {
      const double now = dds::monotonicSeconds();
      if (!accepted(state_, codec::decodeState(state_msg_, in), state_msg_.header(), i_)) {
        continue;
      }
      if (state_msg_.agent_count() != n_) {  // another team's word on its agents
        state_.countRejected();
        ++rejected_;
        continue;
      }
      if (!stateInRange(state_msg_.header(), now)) {
        ++states_ahead_;
        continue;
      }
      simulator_.heard(now);
      state_latency_.add(codec::ageUs(state_msg_.header()));
      measurement_ = in.measurement;
      wrench_value_ = in.wrench;
      desired_object_ = in.desired_given ? in.desired_object : desired_object_;
      codec::decodeTeamLoss(state_msg_, team_loss_);
      newest_state_ = static_cast<std::int64_t>(state_msg_.header().sequence());
      newest_published_s_ = codec::decode(state_msg_.header().wall_stamp());
      // The earliest publication, less its step's time, is the simulator's schedule.
      const double step0 = dds::monotonicOfWallClock(newest_published_s_) -
                           static_cast<double>(newest_state_) * s_.controlPeriod();
      schedule_moved_ = schedule_moved_ || step0 < step0_s_;
      step0_s_ = std::min(step0_s_, step0);
    }
    if (newest_state_ >= static_cast<std::int64_t>(k)) {
      return true;
    }
    const double left = until_s - dds::monotonicSeconds();
    if (left <= 0.0 || !state_.waitForData(left)) {
      return newest_state_ > handled_;
    }
  }
}

// A state more than the stale limit ahead of this agent's period, and ahead of the
// simulator's schedule, is set aside (state_schedule.hpp): one from a rogue writer would end the
// agent's run early or move its schedule. After the stale limit without a state it is taken.
bool AgentNode::stateInRange(const msg::Header& h, double now_s) const noexcept {
  if (newest_state_ < 0) {
    return true;  // the first state sets the schedule
  }
  const auto stale_steps = static_cast<std::uint64_t>(s_.realtime.stale_periods) *
                           static_cast<std::uint64_t>(s_.realtime.sensor_period_steps);
  const double published_s = dds::monotonicOfWallClock(codec::decode(h.wall_stamp()));
  return runtime::stateInRange(h.sequence(), published_s, period_,
                               {step0_s_, s_.controlPeriod(), stale_steps},
                               now_s - simulator_.lastHeardS());
}

// The simulator is lost (peer_watch.hpp) unless the run is at its end anyway: then its last
// states are what stopped.
bool AgentNode::simulatorLost(std::uint64_t k) noexcept {
  const double now = dds::monotonicSeconds();
  simulator_.update(now, state_.liveness());
  const auto stale_steps = static_cast<std::uint64_t>(stale_s_ / s_.controlPeriod());
  return simulator_.lost() && k + stale_steps + 1 < total_;
}

std::string AgentNode::describeSimulatorLoss() const {
  const double quiet_ms = 1e3 * (simulator_.lostAtS() - simulator_.lastHeardS());
  const dds::WriterLiveness w = state_.liveness();
  char text[400];
  std::snprintf(text, sizeof text,
                "%s: simulator lost (%s): no state since t=%.3f s (step %lld), %.1f ms before "
                "the loss was found; its safe action was sent for %llu periods, %llu states were "
                "set aside as ahead of the schedule (state writers: %d matched, %d alive, %d "
                "not alive)",
                me_.c_str(), describe(simulator_.sign()),
                stepTime(s_, static_cast<std::size_t>(std::max<std::int64_t>(newest_state_, 0))),
                static_cast<long long>(newest_state_), quiet_ms,
                static_cast<unsigned long long>(safe_periods_),
                static_cast<unsigned long long>(states_ahead_), w.matched, w.alive, w.not_alive);
  return text;
}

// A sensor rate below the control rate: the simulator publishes every `stride` steps, and
// every step is computed from the newest sample held, until it is stale_periods sensor periods
// old; then the safe action.
void AgentNode::heldSamplePeriod(std::uint64_t k, double wait_until_s) noexcept {
  const auto stride = static_cast<std::uint64_t>(s_.realtime.sensor_period_steps);
  const std::uint64_t due = k - k % stride;  // the step of the newest sample published by now
  awaitState(due, k == due ? wait_until_s : 0.0);
  drainSideInputs();
  const auto k_signed = static_cast<std::int64_t>(k);
  if (newest_state_ >= 0 &&
      k_signed - newest_state_ <= static_cast<std::int64_t>(stride) * s_.realtime.stale_periods) {
    stepAndPublish(k, measurement_);
    handled_ = k_signed;
    answered_in_period_ += newest_state_ >= static_cast<std::int64_t>(due) ? 1 : 0;
    late_states_ += newest_state_ < static_cast<std::int64_t>(due) ? 1 : 0;
  } else if (handled_ >= 0) {
    ++safe_periods_;
    publish(k, measurement_, side_.safeAction(measurement_, record_), AgentStepStatus::kStale);
  }
}

// Period k: the state of step k is computed in step k; with no fresh state for stale_periods
// periods the arm gets gravity compensation (the safe action), which is counted.
void AgentNode::realTimePeriod(std::uint64_t k, double wait_until_s) noexcept {
  const double woke = dds::monotonicSeconds();
  period_ = k;
  if (s_.realtime.sensor_period_steps > 1) {
    heldSamplePeriod(k, wait_until_s);
    recordPeriod(woke);
    return;
  }
  const bool fresh = awaitState(k, wait_until_s);
  drainSideInputs();  // published before the state: in by now
  if (fresh && newest_state_ > handled_) {
    const auto step = static_cast<std::uint64_t>(newest_state_);
    stepAndPublish(step, measurement_);
    handled_ = newest_state_;
    since_state_ = 0;
    answered_in_period_ += step == k ? 1 : 0;
    late_states_ += step < k ? 1 : 0;
  } else if (++since_state_ > static_cast<std::uint64_t>(s_.realtime.stale_periods) &&
             handled_ >= 0) {
    ++safe_periods_;
    publish(k, measurement_, side_.safeAction(measurement_, record_), AgentStepStatus::kStale);
  }
  recordPeriod(woke);
}

void AgentNode::recordPeriod(double woke_s) noexcept {
  const double busy = dds::monotonicSeconds() - woke_s;
  compute_.add(1e6 * busy);
  overruns_ += busy > s_.controlPeriod() ? 1 : 0;
}

// A periodic thread on the simulator's schedule: step k's period starts agent_phase after the
// simulator published step k, found as the earliest (publication - k dt) of the states seen.
// A phase from one arrival would keep its lateness for the whole run (the first writes and
// deliveries are slow by up to milliseconds). One wall clock serves on one host; across hosts
// it assumes synchronized clocks, and the wait for a late state covers a small offset. The run
// ends with the simulator's last step, whatever was lost on the way.
nlohmann::json AgentNode::runRealTime() {
  if (!awaitState(0, dds::monotonicSeconds() + o_.discovery_timeout_s)) {
    throw RuntimeError(me_ + ": no state from the simulator");
  }
  const double dt = s_.controlPeriod();
  const double phase = s_.realtime.agent_phase * dt;
  const auto first = static_cast<std::uint64_t>(newest_state_);
  if (o_.rejoin) {
    // Joining a running carry: the reference starts where the arm's grasp point is now, so the
    // tracking error starts at zero rather than at the run's initial pose.
    side_.resetReference(measurement_.tip);
    rejoined_at_ = newest_state_;
    std::fprintf(stderr, "%s: rejoined the run at step %llu (t=%.3f s)\n", me_.c_str(),
                 static_cast<unsigned long long>(first), stepTime(s_, first));
  }
  dds::PeriodicTimer timer(dt, dds::monotonicAt(step0_s_ + phase));
  timer.seek(first);
  const double window = (s_.realtime.answer_window - s_.realtime.agent_phase) * dt;
  for (std::uint64_t k = first; k < total_ && handled_ + 1 < static_cast<std::int64_t>(total_);
       ++k) {
    if (o_.stopRequested()) {
      throw RuntimeError(me_ + ": stopped");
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
    realTimePeriod(k, timer.currentDeadline() + window);
    watchAgents(k);
    if (!fault_.empty()) {  // a torque that is not finite: stopped, not sent
      throw RuntimeError(fault_);
    }
  }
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
                              lossRuleText(participant_) + ")"},
      {"rejoined_at_step", rejoined_at_},
      {"injected_delay_overflow", injected_overflow_},
      {"injected_delay_held_ms", injected_hold_ms_.summary()},
      {"state_deadline_missed", state_.deadlineMissed()}};
  stats.update(scheduling_.report());
  return stats;
}

}  // namespace coop::runtime
