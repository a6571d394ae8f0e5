#include "coop/runtime/simulator_lockstep.hpp"

#include <algorithm>

#include "coop/runtime/handshake.hpp"

namespace coop::runtime {

SimulatorLockstep::SimulatorLockstep(SimulatorStep& step) : p_(step) {
  for (std::size_t i = 0; i < p_.n; ++i) {  // the readers are complete: inboxes point into them
    inbox_.emplace_back(p_.command[i], codec::decodeCommand,
                        "simulator: " + p_.topology.topicText(TopicKind::kCommand, i),
                        codec::commandFor(p_.s.jointCount()));
  }
}

// True when every command of step k is in; a fault is kept in the step's fault.
bool SimulatorLockstep::takeCommands(std::uint64_t k) noexcept {
  bool all = true;
  for (std::size_t i = 0; i < p_.n; ++i) {
    const bool had = inbox_[i].ready();
    const StepInput in = pollStep(inbox_[i], k, p_.fault);
    if (isFault(in)) {
      return false;
    }
    if (in == StepInput::kReady && !had) {
      p_.round_trip[i].add(1e6 * (dds::monotonicSeconds() - p_.published_s));
      p_.command_latency[i].add(codec::ageUs(inbox_[i].message().header()));
    }
    all = all && in == StepInput::kReady;
  }
  return all;
}

Advance SimulatorLockstep::advance() noexcept {
  while (p_.progress.take(p_.progress_msg) == dds::TakeStatus::kTaken) {
    recorded_ = std::max(recorded_.load(), p_.progress_msg.header().sequence() + 1);
  }
  if (!started_) {
    started_ = true;
    p_.beginStep(0);
    return Advance::kStepped;
  }
  const std::uint64_t k = next_;
  if (k >= p_.total) {
    return Advance::kWaiting;
  }
  const bool all = takeCommands(k);
  if (!p_.fault.empty()) {
    return Advance::kFailed;
  }
  if (!all || (k + 1 >= window_ && recorded_ < k + 1 - window_)) {
    return Advance::kWaiting;
  }
  for (std::size_t i = 0; i < p_.n; ++i) {
    p_.holdCommand(i, inbox_[i].value());
    const CommandHold::Source source =
        p_.holds[i].torqueFor(k, p_.plant.safeTorque(i), p_.torques[i]);
    p_.plant_status.stale[i] = source == CommandHold::Source::kSafe ? 1 : 0;
    inbox_[i].consume();
  }
  if (!p_.endStep(k)) {
    return Advance::kFailed;
  }
  next_ = k + 1;
  if (k + 1 < p_.total) {
    p_.beginStep(k + 1);
  }
  return Advance::kStepped;
}

std::string SimulatorLockstep::waitingFor() const {
  const std::uint64_t k = next_;
  std::string m = "simulator: at step " + std::to_string(k) + ", waiting for ";
  for (std::size_t i = 0; i < p_.n; ++i) {
    if (k < p_.total && !inbox_[i].ready()) {
      m += p_.topology.topicText(TopicKind::kCommand, i) + ", ";
    }
  }
  return m + "the recorder (it has written " + std::to_string(recorded_.load()) + " steps)";
}

nlohmann::json SimulatorLockstep::run() {
  window_ = recorderWindow(p_.o);
  EventPump pump([this] { return advance(); },
                 [this] { return next_ >= p_.total && recorded_ >= p_.total; });
  for (auto& c : p_.command) {
    c.onData(pump.notifier());
  }
  p_.progress.onData(pump.notifier());
  pump.runUntil({[this] { return next_.load() + recorded_.load(); }, [this] { return p_.fault; },
                 [this] { return waitingFor(); }},
                p_.o.step_timeout_s, p_.o.stop);
  pump.close();
  return nlohmann::json::object();
}

}  // namespace coop::runtime
