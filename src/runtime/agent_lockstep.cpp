#include "coop/runtime/agent_lockstep.hpp"

namespace coop::runtime {

AgentLockstep::AgentLockstep(AgentStep& step)
    : a_(step),
      state_inbox_(step.state, codec::decodeState, step.me + ": state",
                   codec::inputsFor(step.s.jointCount())) {
  for (std::size_t c = 0; c < a_.neighbours.size(); ++c) {  // the readers are complete
    neighbour_inbox_.emplace_back(
        a_.neighbours[c], codec::decodeReference,
        a_.me + ": " + a_.topology.topicText(TopicKind::kReference, a_.side.neighbours()[c]));
  }
  newest_.assign(a_.neighbours.size(), -1);
}

// Everything the neighbours sent up to step k - 1, as the in-process loop delivers it.
StepInput AgentLockstep::takeNeighbours(std::uint64_t k) noexcept {
  for (std::size_t c = 0; c < neighbour_inbox_.size(); ++c) {
    auto& inbox = neighbour_inbox_[c];
    while (k > 0 && newest_[c] < static_cast<std::int64_t>(k) - 1) {
      const auto want = static_cast<std::uint64_t>(newest_[c] + 1);
      const StepInput in = pollStep(inbox, want, a_.fault);
      if (in != StepInput::kReady) {
        awaited_ = static_cast<int>(c);
        return in;
      }
      newest_[c] = static_cast<std::int64_t>(want);
      a_.side.receive(a_.side.neighbours()[c], stepTime(a_.s, static_cast<std::size_t>(want)),
                      inbox.value());
      inbox.consume();
    }
  }
  awaited_ = -1;
  return StepInput::kReady;
}

// Computes step next_ if all its inputs are there.
Advance AgentLockstep::advance() noexcept {
  const std::size_t k = next_;
  if (k >= a_.total) {
    return Advance::kWaiting;
  }
  const bool ready = pollStep(state_inbox_, k, a_.fault) == StepInput::kReady;
  if (!a_.fault.empty()) {
    return Advance::kFailed;
  }
  if (!ready) {
    return Advance::kWaiting;
  }
  const StepInput neighbours = takeNeighbours(k);
  if (neighbours != StepInput::kReady) {
    return a_.fault.empty() ? Advance::kWaiting : Advance::kFailed;
  }
  a_.state_latency.add(codec::ageUs(state_inbox_.message().header()));
  const codec::AgentInputs& in = state_inbox_.value();
  a_.wrench = in.wrench;
  a_.desired_object = in.desired_given ? in.desired_object : a_.desired_object;
  a_.stepAndPublish(k, in.measurement);
  if (!a_.fault.empty()) {
    return Advance::kFailed;
  }
  state_inbox_.consume();
  next_ = k + 1;
  return Advance::kStepped;
}

// The state first: without it the simulator is what is missing (stopped or lost). Then the
// neighbour's reference that holds the step, with what its reader has seen.
std::string AgentLockstep::waitingFor() const {
  const std::string k = std::to_string(next_);
  if (!state_inbox_.ready()) {
    return a_.me + ": no state of step " + k + " from the simulator";
  }
  const int c = awaited_;
  if (c < 0) {
    return a_.me + ": waiting for its inputs of step " + k;
  }
  const auto n = static_cast<std::size_t>(c);
  const auto& reader = a_.neighbours[n];
  return a_.me + ": step " + k + " waits for " +
         a_.topology.topicText(TopicKind::kReference, a_.side.neighbours()[n]) + " of step " +
         std::to_string(newest_[n] + 1) + " (its reader: " + std::to_string(reader.matched()) +
         " writer(s) matched, " + std::to_string(reader.arrivals()) + " sample(s) arrived)";
}

nlohmann::json AgentLockstep::run() {
  EventPump pump([this] { return advance(); }, [this] { return next_ >= a_.total; });
  a_.state.onData(pump.notifier());
  for (auto& r : a_.neighbours) {
    r.onData(pump.notifier());
  }
  pump.runUntil({[this] { return static_cast<std::uint64_t>(next_); }, [this] { return a_.fault; },
                 [this] { return waitingFor(); }},
                a_.o.step_timeout_s, a_.o.stop);
  pump.close();
  return nlohmann::json::object();
}

}  // namespace coop::runtime
