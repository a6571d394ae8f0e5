#pragma once
// Runs a lockstep node's steps in whichever thread delivers their last input (with intraprocess
// delivery, the writer's own, so a step passes without a context switch). One pump at a time;
// a delivery that finds it busy leaves a note to look again, so no input is missed and the pump
// never re-enters itself. The readers' callbacks outlive the pump: they reach it through a gate
// that close() shuts, waiting for a running pump.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>

namespace coop::runtime {

/// What one attempt at the next step did.
enum class Advance {
  kStepped,  // a step was computed; try the next
  kWaiting,  // an input is missing: wait for a delivery
  kFailed,   // the run cannot go on (the node says why)
};

class EventPump {
 public:
  /// `advance` computes the next step if its inputs are there; it must not throw. `done` says
  /// the last step is computed, which wakes runUntil.
  EventPump(std::function<Advance()> advance, std::function<bool()> done);
  ~EventPump() { close(); }
  EventPump(const EventPump&) = delete;
  EventPump& operator=(const EventPump&) = delete;

  /// What a reader's data callback calls (from Fast DDS's delivering thread).
  std::function<void()> notifier() const;
  /// Pumps from a delivering thread: for tests and for sources other than DDS readers.
  void notify() const;

  /// What runUntil reports on a failure or a timeout.
  struct Report {
    std::function<std::uint64_t()> progress;   // changes whenever a step is computed
    std::function<std::string()> failure;      // after kFailed: why
    std::function<std::string()> waiting_for;  // what a timeout names
  };
  /// Waits, pumping from the calling thread as well every `poll_s`, until done, a failure, a
  /// stop (`stop`) or `timeout_s` without progress; throws RuntimeError on all but done. Only
  /// the end and a failure wake this thread: a wake-up per step would cost a context switch.
  void runUntil(const Report& report, double timeout_s, const std::atomic<bool>* stop,
                double poll_s = 0.005);

  void close();

 private:
  struct Gate {
    std::shared_mutex lock;
    std::function<void()> target;
  };
  void pump();

  std::shared_ptr<Gate> gate_;
  std::function<Advance()> advance_;
  std::function<bool()> done_;
  std::mutex pump_lock_;
  std::atomic<bool> again_{false};
  std::mutex done_lock_;
  std::condition_variable done_cv_;
  bool failed_ = false;
};

}  // namespace coop::runtime
