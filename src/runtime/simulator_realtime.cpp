#include "coop/runtime/simulator_realtime.hpp"

#include <cstdio>

#include "coop/core/run/agent_fault.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {

SimulatorRealTime::SimulatorRealTime(SimulatorStep& step)
    : p_(step),
      command_(codec::commandFor(step.s.jointCount())),
      jitter_(step.total),
      compute_(step.total),
      safe_steps_(step.n, 0),
      in_period_(step.n, 0),
      rejected_(step.n, 0),
      ahead_(step.n, 0) {
  const double stale_s = p_.s.realtime.stale_periods * p_.s.controlPeriod();
  // An agent whose lease lapsed, or without a lease one silent for agent_lost_after_s, is lost
  // (its arm is on the safe torque from the stale limit on, whatever this says).
  const double agent_silence_s = agentSilenceS(p_.s, p_.o, p_.participant);
  for (std::size_t i = 0; i < p_.n; ++i) {
    agents_watched_.push_back(
        {"agent " + std::to_string(i + 1), PeerWatch({agent_silence_s, stale_s}), {}, -1});
  }
  // The recorder's heartbeat (its progress, ten times a second) missing for the step timeout
  // is its loss.
  recorder_watched_ = {"recorder", PeerWatch({p_.o.step_timeout_s, stale_s}), {}, -1};
}

// A command is used when the codec takes it, it comes from its agent and it answers a state
// already published (step k or before); otherwise it is counted (refused, or ahead) and the
// last good one held.
void SimulatorRealTime::takeCommands(std::size_t i, std::uint64_t k, double published_s) noexcept {
  codec::Command& c = command_;
  SimulatorStep::CommandReader& reader = p_.command[i];
  while (reader.take(command_msg_) == dds::TakeStatus::kTaken) {
    if (codec::decodeCommand(command_msg_, c) != codec::Decoded::kOk ||
        codec::checkOrigin(command_msg_.header(), i, p_.total) != codec::Decoded::kOk) {
      ++rejected_[i];
      reader.countRejected();
      continue;
    }
    if (c.for_step > k) {  // an agent's safe action on its own clock while this step was late
      ++ahead_[i];
      continue;
    }
    agents_watched_[i].watch.heard(dds::monotonicSeconds());
    p_.holdCommand(i, c);
    if (c.for_step == k) {
      ++in_period_[i];
      p_.round_trip[i].add(1e6 * (dds::monotonicSeconds() - published_s));
      p_.command_latency[i].add(codec::ageUs(command_msg_.header()));
    }
  }
}

// Blocks until the commands still missing for step k may all be in (not polling): this
// thread, the highest priority of the run, wakes once the last of them arrives, not once per
// agent, and leaves the cores to the agents meanwhile. At the window's end, what came is taken.
void SimulatorRealTime::collectCommands(std::uint64_t k, double answer_by_s) noexcept {
  const double published = p_.published_s;
  for (;;) {
    const std::uint64_t arrived = commands_arrived_->count();  // before the takes
    std::uint64_t missing = 0;
    for (std::size_t i = 0; i < p_.n; ++i) {
      takeCommands(i, k, published);
      missing += p_.holds[i].hasCommand() && p_.holds[i].newestStep() >= k ? 0 : 1;
    }
    if (missing == 0) {
      return;
    }
    const double left = answer_by_s - dds::monotonicSeconds();
    if (left <= 0.0 || !commands_arrived_->waitFor(arrived + missing, left)) {
      for (std::size_t i = 0; i < p_.n; ++i) {
        takeCommands(i, k, published);
      }
      return;
    }
  }
}

// Step k: inputs out at the period's start, the commands that arrived within the answer
// window in, the torques held over the period from CommandHold's rule.
void SimulatorRealTime::step(std::size_t k, double period_start_s) noexcept {
  const double woke = dds::monotonicSeconds();
  p_.beginStep(k);
  const double published = dds::monotonicSeconds();
  for (Watched& w : agents_watched_) {
    w.watch.asked(published);  // each agent owes an answer to state k from here
  }
  const double wait_from = dds::monotonicSeconds();
  collectCommands(k, period_start_s + p_.s.realtime.answer_window * p_.s.controlPeriod());
  const double waited = dds::monotonicSeconds() - wait_from;
  for (std::size_t i = 0; i < p_.n; ++i) {
    const bool safe = p_.holds[i].torqueFor(k, p_.plant.safeTorque(i), p_.torques[i]) ==
                      CommandHold::Source::kSafe;
    p_.plant_status.stale[i] = safe ? 1 : 0;
    safe_steps_[i] += safe ? 1 : 0;
  }
  if (!p_.endStep(k)) {  // run() stops on it
    return;
  }
  // Compute time excludes the wait for the agents' answers, which is the agents' time.
  const double elapsed = dds::monotonicSeconds() - woke;
  compute_.add(1e6 * (elapsed - waited));
  overruns_ += elapsed > p_.s.controlPeriod() ? 1 : 0;
}

// Each node's first and latest loss and return, by step; the run goes on without a lost node
// (its arm on the safe torque, by CommandHold's rule).
void SimulatorRealTime::watchPeers(std::uint64_t k) noexcept {
  const double now = dds::monotonicSeconds();
  auto judge = [now, k](Watched& w, const dds::WriterLiveness& writer) {
    const PeerChange change = w.watch.update(now, writer);
    w.record.note(change, static_cast<std::int64_t>(k), w.watch.sign());
    return change;
  };
  for (std::size_t i = 0; i < p_.n; ++i) {
    const AgentFault* fault = faultOf(p_.s.faults, i);
    if (judge(agents_watched_[i], p_.command[i].liveness()) == PeerChange::kLost &&
        fault != nullptr && fault->variant == AgentFault::Variant::kRelease &&
        agents_watched_[i].released_step < 0) {
      // The release variant: the arm's gripper lets go once its controller is found lost.
      p_.plant.releaseGrasp(i);
      agents_watched_[i].released_step = static_cast<std::int64_t>(k);
    }
    static_assert(static_cast<std::uint32_t>(LossSign::kUnmatched) + 1 == codec::kLossCodes,
                  "the wire's loss codes are LossSign's values");
    p_.team_loss.code[i] = static_cast<std::uint32_t>(agents_watched_[i].watch.sign());
  }
  while (p_.progress.take(p_.progress_msg) == dds::TakeStatus::kTaken) {
    recorder_watched_.watch.heard(now);  // the recorder's heartbeat
  }
  judge(recorder_watched_, p_.progress.liveness());
}

nlohmann::json SimulatorRealTime::peerReport() const {
  nlohmann::json lost = nlohmann::json::array();
  auto add = [&](const Watched& w) {
    if (w.record.lost_step >= 0) {
      nlohmann::json entry = lossReport(
          w.record, w.watch, stepTime(p_.s, static_cast<std::size_t>(w.record.lost_step)));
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

void SimulatorRealTime::printLosses() const {
  for (const Watched& w : agents_watched_) {
    const LossRecord& r = w.record;
    if (r.lost_step >= 0) {
      std::fprintf(
          stderr, "simulator: %s lost at step %lld (t=%.3f s, %s); its arm %s%s\n", w.node.c_str(),
          static_cast<long long>(r.lost_step),
          stepTime(p_.s, static_cast<std::size_t>(r.lost_step)), describe(r.sign),
          w.released_step >= 0 ? "let go of the object (the release variant)"
                               : "was held on the safe torque",
          r.back_step >= 0 ? ("; back at step " + std::to_string(r.back_step)).c_str() : "");
    }
  }
  const LossRecord& r = recorder_watched_.record;
  if (r.lost_step >= 0) {
    std::fprintf(stderr,
                 "simulator: the recorder was lost at step %lld (t=%.3f s, %s); the run "
                 "went on without it\n",
                 static_cast<long long>(r.lost_step),
                 stepTime(p_.s, static_cast<std::size_t>(r.lost_step)), describe(r.sign));
  }
}

// Step k starts at t0 + k dt on the wall clock.
nlohmann::json SimulatorRealTime::run() {
  for (auto& c : p_.command) {  // no command flows before the first state
    c.onData([latch = commands_arrived_] { latch->arrived(); });
  }
  dds::PeriodicTimer timer(p_.s.controlPeriod(), dds::monotonicIn(0.1));
  recorder_watched_.watch.heard(dds::monotonicSeconds());  // it said ready: present from here
  for (std::size_t k = 0; k < p_.total; ++k) {
    if (p_.o.stopRequested()) {
      throw RuntimeError("simulator: stopped at step " + std::to_string(k));
    }
    jitter_.add(1e6 * timer.waitNext());
    step(k, timer.currentDeadline());
    if (!p_.fault.empty()) {
      throw RuntimeError(p_.fault);
    }
    watchPeers(k);
  }
  printLosses();
  return report();
}

nlohmann::json SimulatorRealTime::report() const {
  nlohmann::json deadline_missed = nlohmann::json::array();
  for (std::size_t i = 0; i < p_.n; ++i) {
    deadline_missed.push_back(p_.command[i].deadlineMissed());
  }
  nlohmann::json stats{{"wake_up_jitter_us", jitter_.summary()},
                       {"compute_us", compute_.summary()},
                       {"overruns", overruns_},
                       {"safe_torque_steps", safe_steps_},
                       {"commands_in_period", in_period_},
                       {"commands_rejected", rejected_},
                       {"commands_ahead", ahead_},
                       {"peers_lost", peerReport()},
                       {"losses_found_by", lossRuleText(p_.participant)},
                       {"command_deadline_missed", deadline_missed}};
  stats.update(p_.scheduling.report());
  return stats;
}

}  // namespace coop::runtime
