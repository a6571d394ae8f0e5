#pragma once
// The lockstep protocol's read side: one input topic of a node, looked at for the sample of a
// given step. Every outcome is a value, so a step never throws: the sample is there; not yet;
// Fast DDS's history was busy (look again); a later step came first (an earlier one was lost);
// the sample is malformed. Generic over the reader, so it is tested without DDS.

#include <cstdint>
#include <string>

#include "coop/middleware/participant.hpp"
#include "coop/runtime/codec.hpp"

namespace coop::runtime {

enum class StepInput {
  kReady,       // step k's sample is taken and decoded
  kNotYet,      // the reader holds nothing for step k yet
  kBusy,        // the reader's history lock timed out: nothing was taken, look again
  kOutOfOrder,  // a later step's sample came first: step k's was lost
  kMalformed,   // step k's sample came, and the codec refused it
};

/// `Source` has `Message` and `dds::TakeStatus take(Message&)` (dds::Reader or a test fake).
/// `decode` is a codec function from the message to the core's value.
template <typename Source, typename Value>
class LockstepInbox {
 public:
  using Message = typename Source::Message;
  using Decode = codec::Decoded (*)(const Message&, Value&);

  /// `initial`: a value the codec can decode into (sized for the run's agents).
  LockstepInbox(Source& source, Decode decode, std::string what, Value initial = Value())
      : source_(&source), decode_(decode), what_(std::move(what)), value_(std::move(initial)) {}

  /// Looks for step k's sample; older ones are skipped. Once kReady, stays so until consume().
  StepInput poll(std::uint64_t k) noexcept {
    if (ready_) {
      return StepInput::kReady;
    }
    for (;;) {
      const dds::TakeStatus taken = source_->take(message_);
      if (taken != dds::TakeStatus::kTaken) {
        return taken == dds::TakeStatus::kLockTimeout ? StepInput::kBusy : StepInput::kNotYet;
      }
      received_ = message_.header().sequence();
      if (received_ > k) {
        return StepInput::kOutOfOrder;
      }
      // An older step's sample is skipped, but decoded first: a bad sample stops the run
      // whatever step it claims (value_ is not ready, so decoding into it changes nothing).
      decoded_ = decode_(message_, value_);
      if (decoded_ != codec::Decoded::kOk) {
        return StepInput::kMalformed;
      }
      if (received_ < k) {
        continue;
      }
      ready_ = true;
      return StepInput::kReady;
    }
  }
  bool ready() const noexcept { return ready_; }
  /// The step is done with this input: the next poll looks for a new sample.
  void consume() noexcept { ready_ = false; }
  const Value& value() const noexcept { return value_; }
  const Message& message() const noexcept { return message_; }
  const std::string& what() const noexcept { return what_; }

  /// The error text for an outcome that stops the run (built after the step, not in it).
  std::string describe(StepInput outcome, std::uint64_t k) const {
    if (outcome == StepInput::kOutOfOrder) {
      return what_ + ": received step " + std::to_string(received_) + " while waiting for step " +
             std::to_string(k);
    }
    if (outcome == StepInput::kMalformed) {
      const std::string claimed =
          received_ == k ? "" : " (a sample stamped step " + std::to_string(received_) + ")";
      return what_ + " at step " + std::to_string(k) + claimed + ": " + codec::describe(decoded_) +
             "; refusing it";
    }
    return what_ + ": step " + std::to_string(k) + " not there";
  }

 private:
  Source* source_;
  Decode decode_;
  std::string what_;
  Message message_;
  Value value_;
  bool ready_ = false;
  std::uint64_t received_ = 0;
  codec::Decoded decoded_ = codec::Decoded::kOk;
};

/// True for the outcomes after which the lockstep run cannot go on.
inline bool isFault(StepInput s) noexcept {
  return s == StepInput::kOutOfOrder || s == StepInput::kMalformed;
}

/// Polls `inbox` for step k; the first fault's description goes to `fault`, which the node
/// reports after the step.
template <typename Inbox>
StepInput pollStep(Inbox& inbox, std::uint64_t k, std::string& fault) noexcept {
  const StepInput in = inbox.poll(k);
  if (isFault(in) && fault.empty()) {
    try {
      fault = inbox.describe(in, k);
    } catch (...) {
      fault = "input fault";  // no memory for the text (short: no allocation); still a stop
    }
  }
  return in;
}

}  // namespace coop::runtime
