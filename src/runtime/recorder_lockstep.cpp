#include "coop/runtime/recorder_lockstep.hpp"

#include <algorithm>
#include <exception>

namespace coop::runtime {

RecorderLockstep::RecorderLockstep(RecorderStep& step)
    : p_(step),
      inbox_(step.status, codec::decodePlantStatus,
             "recorder: " + step.topology.topicText(TopicKind::kPlantStatus),
             codec::PlantStatus(step.n, step.s.jointCount())) {}

Advance RecorderLockstep::advance() noexcept {
  const std::size_t k = next_;
  if (k >= p_.total) {
    return Advance::kWaiting;
  }
  const bool complete = pollStep(inbox_, k, fault_) == StepInput::kReady;
  if (!fault_.empty()) {
    return Advance::kFailed;
  }
  if (!complete) {
    return Advance::kWaiting;
  }
  try {
    p_.record(inbox_.value(), k);
  } catch (const std::exception& e) {  // the disk is full: the run cannot go on
    fault_ = e.what();
    return Advance::kFailed;
  }
  inbox_.consume();
  next_ = k + 1;
  if ((k + 1) % progress_stride_ == 0 || k + 1 == p_.total) {
    p_.sayProgress(k);
  }
  return Advance::kStepped;
}

std::string RecorderLockstep::waitingFor() const {
  return "recorder: step " + std::to_string(next_) + " lacks " +
         p_.topology.topicText(TopicKind::kPlantStatus) +
         " (a best-effort profile may have lost it)";
}

// Polled from this thread, never from a delivering one: with intraprocess delivery that would
// be the simulator's, and writing rows there would put the CSV on its critical path. The
// simulator runs up to a window ahead; progress goes back every quarter of it.
void RecorderLockstep::run() {
  progress_stride_ = std::max<std::uint64_t>(1, recorderWindow(p_.o) / 4);
  EventPump pump([this] { return advance(); }, [this] { return next_ >= p_.total; });
  pump.runUntil({[this] { return static_cast<std::uint64_t>(next_); }, [this] { return fault_; },
                 [this] { return waitingFor(); }},
                p_.o.step_timeout_s, p_.o.stop, 0.001);
  pump.close();
  // The simulator ends its run on the last step's progress: it must arrive before this
  // participant goes, or a datagram lost on UDP is never sent again (the simulator waited for
  // step 4000 of 4000 until its step timeout).
  p_.progress.waitForAcknowledgments(p_.o.step_timeout_s);
}

}  // namespace coop::runtime
