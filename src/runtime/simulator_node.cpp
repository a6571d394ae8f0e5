#include "coop/runtime/simulator_node.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <thread>

#include "coop/core/run/finite_check.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/middleware_report.hpp"

namespace coop::runtime {
namespace {

// A reliable writer deleted right after its last sample can take it along: the tail waits
// this long for acknowledgements before the participant goes.
constexpr double kFinalAckTimeoutS = 1.0;

}  // namespace

SimulatorNode::SimulatorNode(const Scenario& s, const Options& o)
    : s_(s),
      o_(o),
      n_(s.agentCount()),
      topology_(s, o.mode, o.topic_prefix),
      scheduling_(s, o, NodeRole::kSimulator, "coop_simulator"),
      participant_(o.domain, nodeProfiles(s, o, "simulator")),
      endpoints_(participant_, topology_, {Role::kSimulator}),
      command_(endpoints_.readers<TopicKind::kCommand>(Party::kTheNode)),
      desired_(endpoints_.writer<TopicKind::kObjectDesired>()),
      object_(endpoints_.writer<TopicKind::kObjectState>()),
      status_(endpoints_.writer<TopicKind::kPlantStatus>()),
      progress_(endpoints_.reader<TopicKind::kRecorderProgress>(Party::kTheNode)),
      ready_(endpoints_.reader<TopicKind::kReady>(Party::kTheNode)),
      plant_(s),
      total_(totalSteps(s)),
      holds_(n_, CommandHold(static_cast<std::uint64_t>(s.realtime.stale_periods))),
      torques_(n_, Vec3::Zero()),
      plant_status_(n_),
      jitter_(total_),
      compute_(total_),
      safe_steps_(n_, 0),
      in_period_(n_, 0),
      rejected_(n_, 0),
      ahead_(n_, 0) {
  for (std::size_t i = 0; i < n_; ++i) {
    gives_desired_.push_back(topology_.stateCarriesDesired(i) ? 1 : 0);
    state_.push_back(endpoints_.writer<TopicKind::kState>(i));
    wrench_.push_back(endpoints_.writer<TopicKind::kExternalWrench>(i));
    round_trip_.emplace_back(total_);
    command_latency_.emplace_back(total_);
  }
  for (std::size_t i = 0; i < n_; ++i) {  // after command_ is complete: inboxes point into it
    inbox_.emplace_back(command_[i], codec::decodeCommand,
                        "simulator: command of agent " + std::to_string(i + 1));
  }
  const double stale_s = s.realtime.stale_periods * s.controlPeriod();
  // Real time: an agent whose lease lapsed, or without a lease one silent for
  // agent_lost_after_s, is lost (its arm is on the safe torque from the stale limit on, whatever
  // this says); lockstep waits for it up to the step timeout.
  const double agent_silence_s = agentSilenceS(s, o, participant_);
  for (std::size_t i = 0; i < n_; ++i) {
    agents_watched_.push_back(
        {"agent " + std::to_string(i + 1), PeerWatch({agent_silence_s, stale_s}), {}, -1});
  }
  // Real time: the recorder's heartbeat (its progress, ten times a second) missing for the step
  // timeout is its loss; in lockstep its progress is part of the barrier.
  const double recorder_silence_s =
      o.mode == Mode::kRealTime ? o.step_timeout_s : std::numeric_limits<double>::infinity();
  recorder_watched_ = {"recorder", PeerWatch({recorder_silence_s, stale_s}), {}, -1};
  team_loss_.count = static_cast<std::uint32_t>(n_);
  scheduling_.participantReady();
}

void SimulatorNode::connect() {
  checkMode(o_, true);
  waitForDiscovery(
      "simulator", o_, participant_, [this] { return endpoints_.matchedEverything(); },
      [this] { return endpoints_.unmatched(); });
  awaitReady(ready_, n_ + 1, scenarioDigest(s_), o_);  // the recorder is 0, the agents 1 .. N
}

// Step k begins: each state at t_k goes out with the tip's h_ei and, for an agent that hears
// the leader, the desired object; the wrench and desired-object topics only for a listener.
void SimulatorNode::beginStep(std::size_t k) noexcept {
  plant_.beginStep(k);
  const double t = stepTime(s_, k);
  const CartesianState& desired = plant_.desiredObject();
  if (desired_.matched() > 0) {
    codec::stamp(object_msg_.header(), 0, k, t, msg::FRAME_WORLD);
    codec::encodeObject(desired, msg::OBJECT_DESIRED, object_msg_);
    desired_.write(object_msg_);
  }
  // The sensor topics at the scenario's sensor rate in real time; lockstep needs every step.
  const bool sense = o_.mode == Mode::kLockstep ||
                     k % static_cast<std::size_t>(s_.realtime.sensor_period_steps) == 0;
  for (std::size_t i = 0; i < n_ && sense; ++i) {
    if (wrench_[i].matched() > 0) {  // the agents take it from their state: for a listener
      codec::stamp(wrench_msg_.header(), i, k, t, msg::FRAME_WORLD);
      codec::encodeWrench(plant_.externalWrench(i), wrench_msg_);
      wrench_[i].write(wrench_msg_);
    }
    codec::stamp(state_msg_.header(), i, k, t, msg::FRAME_WORLD);
    codec::encodeState(plant_.measurement(i), plant_.appliedTorque(i), plant_.externalWrench(i),
                       gives_desired_[i] != 0 ? &desired : nullptr, team_loss_, state_msg_);
    state_[i].write(state_msg_);
  }
  // Round trips run from the state the command answers: the newest one published.
  published_s_ = sense ? dds::monotonicSeconds() : published_s_;
}

// Step k's record for the recorder, once integrated.
void SimulatorNode::publishStatus(std::size_t k) noexcept {
  plant_status_.record = plant_.record();
  const double t = stepTime(s_, k);
  codec::stamp(status_msg_.header(), 0, k, t, msg::FRAME_WORLD);
  codec::encodePlantStatus(plant_status_, status_msg_);
  status_.write(status_msg_);
  if (object_.matched() > 0) {  // a write costs tens of microseconds: only for a listener
    codec::stamp(object_msg_.header(), 0, k, t, msg::FRAME_WORLD);
    codec::encodeObject(plant_.record().object_actual, msg::OBJECT_MEASURED, object_msg_);
    object_.write(object_msg_);
  }
}

// The recorder leaves first, then the simulator, then the agents (agent_node.cpp says why):
// the simulator waits for the readers of its status to go, bounded by the step timeout.
void SimulatorNode::finishWrites() noexcept {
  status_.waitForAcknowledgments(kFinalAckTimeoutS);
  for (auto& w : state_) {
    w.waitForAcknowledgments(kFinalAckTimeoutS);
  }
  const double until = dds::monotonicSeconds() + o_.step_timeout_s;
  // A lost recorder stays matched until discovery drops it: nothing to wait for.
  while (status_.matched() > 0 && !recorder_watched_.watch.lost() &&
         dds::monotonicSeconds() < until && !o_.stopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

nlohmann::json SimulatorNode::latencyStats() const {
  nlohmann::json trips = nlohmann::json::array();
  nlohmann::json latencies = nlohmann::json::array();
  for (std::size_t i = 0; i < n_; ++i) {
    trips.push_back(round_trip_[i].summary());
    latencies.push_back(command_latency_[i].summary());
  }
  return {{"state_to_command_round_trip_us", trips}, {"command_one_way_us", latencies}};
}

nlohmann::json SimulatorNode::run() {
  const dds::ProcessUsage usage_at_start = dds::processUsage();
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json stats = o_.mode == Mode::kLockstep ? runLockstep() : runRealTime();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  finishWrites();
  stats["steps"] = total_;
  stats["wall_time_s"] = wall;
  stats["real_time_factor"] = static_cast<double>(total_) * s_.controlPeriod() / wall;
  stats.update(latencyStats());
  stats["middleware"] =
      nodeMiddlewareReport(participant_, usage_at_start, wall, total_, o_.in_one_process);
  return stats;
}

// ---- lockstep ------------------------------------------------------------------------------

// True when every command of step k is in; a fault is kept in fault_.
bool SimulatorNode::takeLockstepCommands(std::uint64_t k) noexcept {
  bool all = true;
  for (std::size_t i = 0; i < n_; ++i) {
    const bool had = inbox_[i].ready();
    const StepInput in = pollStep(inbox_[i], k, fault_);
    if (isFault(in)) {
      return false;
    }
    if (in == StepInput::kReady && !had) {
      round_trip_[i].add(1e6 * (dds::monotonicSeconds() - published_s_));
      command_latency_[i].add(codec::ageUs(inbox_[i].message().header()));
    }
    all = all && in == StepInput::kReady;
  }
  return all;
}

// Event driven, as the agents: step k's end runs in the thread that delivers its last command
// (the agent's own with intraprocess delivery), so no thread of the simulator wakes per step.
// The simulator runs at most `window_` steps ahead of the recorder.
Advance SimulatorNode::lockstepAdvance() noexcept {
  while (progress_.take(progress_msg_) == dds::TakeStatus::kTaken) {
    recorded_ = std::max(recorded_.load(), progress_msg_.header().sequence() + 1);
  }
  if (!started_) {
    started_ = true;
    beginStep(0);
    return Advance::kStepped;
  }
  const std::uint64_t k = next_;
  if (k >= total_) {
    return Advance::kWaiting;
  }
  const bool all = takeLockstepCommands(k);
  if (!fault_.empty()) {
    return Advance::kFailed;
  }
  if (!all || (k + 1 >= window_ && recorded_ < k + 1 - window_)) {
    return Advance::kWaiting;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    holds_[i].accept(k, inbox_[i].value().torque);
    holds_[i].torqueFor(k, plant_.safeTorque(i), torques_[i]);
    inbox_[i].consume();
  }
  plant_.endStep(torques_);
  if (const NonFinite bad = firstNonFinite(plant_.record())) {
    fault_ = "simulator: the run stopped at " + describeNonFinite(bad, k, stepTime(s_, k));
    return Advance::kFailed;
  }
  publishStatus(k);
  next_ = k + 1;
  if (k + 1 < total_) {
    beginStep(k + 1);
  }
  return Advance::kStepped;
}

std::string SimulatorNode::lockstepWaitingFor() const {
  const std::uint64_t k = next_;
  std::string m = "simulator: at step " + std::to_string(k) + ", waiting for ";
  for (std::size_t i = 0; i < n_; ++i) {
    if (k < total_ && !inbox_[i].ready()) {
      m += "the command of agent " + std::to_string(i + 1) + ", ";
    }
  }
  return m + "the recorder (it has written " + std::to_string(recorded_.load()) + " steps)";
}

nlohmann::json SimulatorNode::runLockstep() {
  window_ = recorderWindow(o_);
  EventPump pump([this] { return lockstepAdvance(); },
                 [this] { return next_ >= total_ && recorded_ >= total_; });
  for (auto& c : command_) {
    c.onData(pump.notifier());
  }
  progress_.onData(pump.notifier());
  pump.runUntil({[this] { return next_.load() + recorded_.load(); }, [this] { return fault_; },
                 [this] { return lockstepWaitingFor(); }},
                o_.step_timeout_s, o_.stop);
  pump.close();
  return nlohmann::json::object();
}

// ---- real time -----------------------------------------------------------------------------

// A command is used when the codec takes it, it comes from its agent and it answers a state
// already published (step k or before); otherwise it is counted (refused, or ahead) and the
// last good one held.
void SimulatorNode::takeCommands(std::size_t i, std::uint64_t k, double published_s) noexcept {
  codec::Command c;
  while (command_[i].take(command_msg_) == dds::TakeStatus::kTaken) {
    if (codec::decodeCommand(command_msg_, c) != codec::Decoded::kOk ||
        codec::checkOrigin(command_msg_.header(), i, total_) != codec::Decoded::kOk) {
      ++rejected_[i];
      command_[i].countRejected();
      continue;
    }
    if (c.for_step > k) {  // an agent's safe action on its own clock while this step was late
      ++ahead_[i];
      continue;
    }
    agents_watched_[i].watch.heard(dds::monotonicSeconds());
    holds_[i].accept(c.for_step, c.torque);
    if (c.for_step == k) {
      ++in_period_[i];
      round_trip_[i].add(1e6 * (dds::monotonicSeconds() - published_s));
      command_latency_[i].add(codec::ageUs(command_msg_.header()));
    }
  }
}

// Blocks until the commands still missing for step k may all be in (not polling): this
// thread, the highest priority of the run, wakes once the last of them arrives, not once per
// agent, and leaves the cores to the agents meanwhile. At the window's end, what came is taken.
void SimulatorNode::collectCommands(std::uint64_t k, double answer_by_s) noexcept {
  const double published = published_s_;
  for (;;) {
    const std::uint64_t arrived = commands_arrived_->count();  // before the takes
    std::uint64_t missing = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      takeCommands(i, k, published);
      missing += holds_[i].hasCommand() && holds_[i].newestStep() >= k ? 0 : 1;
    }
    if (missing == 0) {
      return;
    }
    const double left = answer_by_s - dds::monotonicSeconds();
    if (left <= 0.0 || !commands_arrived_->waitFor(arrived + missing, left)) {
      for (std::size_t i = 0; i < n_; ++i) {
        takeCommands(i, k, published);
      }
      return;
    }
  }
}

// Step k: inputs out at the period's start, the commands that arrived within the answer
// window in, the torques held over the period from CommandHold's rule.
void SimulatorNode::realTimeStep(std::size_t k, double period_start_s) noexcept {
  const double woke = dds::monotonicSeconds();
  beginStep(k);
  const double wait_from = dds::monotonicSeconds();
  collectCommands(k, period_start_s + s_.realtime.answer_window * s_.controlPeriod());
  const double waited = dds::monotonicSeconds() - wait_from;
  for (std::size_t i = 0; i < n_; ++i) {
    const bool safe =
        holds_[i].torqueFor(k, plant_.safeTorque(i), torques_[i]) == CommandHold::Source::kSafe;
    plant_status_.stale[i] = safe ? 1 : 0;
    safe_steps_[i] += safe ? 1 : 0;
  }
  plant_.endStep(torques_);
  if (const NonFinite bad = firstNonFinite(plant_.record())) {  // runRealTime stops on it
    fault_ = "simulator: the run stopped at " + describeNonFinite(bad, k, stepTime(s_, k));
    return;
  }
  publishStatus(k);
  // Compute time excludes the wait for the agents' answers, which is the agents' time.
  const double elapsed = dds::monotonicSeconds() - woke;
  compute_.add(1e6 * (elapsed - waited));
  overruns_ += elapsed > s_.controlPeriod() ? 1 : 0;
}

// Each node's first and latest loss and return, by step; the run goes on without a lost node (its
// arm on the safe torque, by CommandHold's rule).
void SimulatorNode::watchPeers(std::uint64_t k) noexcept {
  const double now = dds::monotonicSeconds();
  auto judge = [now, k](Watched& w, const dds::WriterLiveness& writer) {
    const PeerChange change = w.watch.update(now, writer);
    w.record.note(change, static_cast<std::int64_t>(k), w.watch.sign());
    return change;
  };
  for (std::size_t i = 0; i < n_; ++i) {
    const AgentFault* fault = faultOf(s_.faults, i);
    if (judge(agents_watched_[i], command_[i].liveness()) == PeerChange::kLost &&
        fault != nullptr && fault->variant == AgentFault::Variant::kRelease &&
        agents_watched_[i].released_step < 0) {
      // The release variant: the arm's gripper lets go once its controller is found lost.
      plant_.releaseGrasp(i);
      agents_watched_[i].released_step = static_cast<std::int64_t>(k);
    }
    static_assert(static_cast<std::uint32_t>(LossSign::kUnmatched) + 1 == codec::kLossCodes,
                  "the wire's loss codes are LossSign's values");
    team_loss_.code[i] = static_cast<std::uint32_t>(agents_watched_[i].watch.sign());
  }
  while (progress_.take(progress_msg_) == dds::TakeStatus::kTaken) {
    recorder_watched_.watch.heard(now);  // the recorder's heartbeat
  }
  judge(recorder_watched_, progress_.liveness());
}

nlohmann::json SimulatorNode::peerReport() const {
  nlohmann::json lost = nlohmann::json::array();
  auto add = [&](const Watched& w) {
    if (w.record.lost_step >= 0) {
      nlohmann::json entry =
          lossReport(w.record, w.watch, stepTime(s_, static_cast<std::size_t>(w.record.lost_step)));
      entry["node"] = w.node;
      entry["released_at_step"] = w.released_step;
      lost.push_back(std::move(entry));
    }
  };
  for (const Watched& w : agents_watched_) {
    add(w);
  }
  add(recorder_watched_);
  return lost;
}

// Step k starts at t0 + k dt on the wall clock.
nlohmann::json SimulatorNode::runRealTime() {
  for (auto& c : command_) {  // no command flows before the first state
    c.onData([latch = commands_arrived_] { latch->arrived(); });
  }
  dds::PeriodicTimer timer(s_.controlPeriod(), dds::monotonicIn(0.1));
  recorder_watched_.watch.heard(dds::monotonicSeconds());  // it said ready: present from here
  for (std::size_t k = 0; k < total_; ++k) {
    if (o_.stopRequested()) {
      throw RuntimeError("simulator: stopped at step " + std::to_string(k));
    }
    jitter_.add(1e6 * timer.waitNext());
    realTimeStep(k, timer.currentDeadline());
    if (!fault_.empty()) {
      throw RuntimeError(fault_);
    }
    watchPeers(k);
  }
  for (const Watched& w : agents_watched_) {
    const LossRecord& r = w.record;
    if (r.lost_step >= 0) {
      std::fprintf(
          stderr, "simulator: %s lost at step %lld (t=%.3f s, %s); its arm %s%s\n", w.node.c_str(),
          static_cast<long long>(r.lost_step), stepTime(s_, static_cast<std::size_t>(r.lost_step)),
          describe(r.sign),
          w.released_step >= 0 ? "let go of the object (the release variant)"
                               : "was held on the safe torque",
          r.back_step >= 0 ? ("; back at step " + std::to_string(r.back_step)).c_str() : "");
    }
  }
  if (recorder_watched_.record.lost_step >= 0) {
    std::fprintf(stderr,
                 "simulator: the recorder was lost at step %lld (t=%.3f s, %s); the run "
                 "went on without it\n",
                 static_cast<long long>(recorder_watched_.record.lost_step),
                 stepTime(s_, static_cast<std::size_t>(recorder_watched_.record.lost_step)),
                 describe(recorder_watched_.record.sign));
  }
  nlohmann::json deadline_missed = nlohmann::json::array();
  for (std::size_t i = 0; i < n_; ++i) {
    deadline_missed.push_back(command_[i].deadlineMissed());
  }
  nlohmann::json stats{{"wake_up_jitter_us", jitter_.summary()},
                       {"compute_us", compute_.summary()},
                       {"overruns", overruns_},
                       {"safe_torque_steps", safe_steps_},
                       {"commands_in_period", in_period_},
                       {"commands_rejected", rejected_},
                       {"commands_ahead", ahead_},
                       {"peers_lost", peerReport()},
                       {"losses_found_by", lossRuleText(participant_)},
                       {"command_deadline_missed", deadline_missed}};
  stats.update(scheduling_.report());
  return stats;
}

}  // namespace coop::runtime
