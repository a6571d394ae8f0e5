#include "coop/runtime/event_pump.hpp"

#include <chrono>

#include "coop/runtime/options.hpp"

namespace coop::runtime {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

EventPump::EventPump(std::function<Advance()> advance, std::function<bool()> done)
    : gate_(std::make_shared<Gate>()), advance_(std::move(advance)), done_(std::move(done)) {
  gate_->target = [this] { pump(); };
}

std::function<void()> EventPump::notifier() const {
  return [gate = gate_] {
    if (gate->lock.try_lock_shared()) {
      if (gate->target) {
        gate->target();
      }
      gate->lock.unlock_shared();
    }
  };
}

void EventPump::notify() const {
  notifier()();
}

void EventPump::runUntil(const Report& report, double timeout_s, const std::atomic<bool>* stop,
                         double poll_s) {
  std::uint64_t seen = report.progress();
  auto last = Clock::now();
  for (;;) {
    {
      std::shared_lock<std::shared_mutex> open(gate_->lock);
      if (gate_->target) {
        gate_->target();
      }
    }
    {
      std::unique_lock<std::mutex> lock(done_lock_);
      if (failed_) {
        throw RuntimeError(report.failure());
      }
      if (done_()) {
        return;
      }
      done_cv_.wait_for(lock, std::chrono::duration<double>(poll_s));
    }
    const std::uint64_t now = report.progress();
    if (now != seen) {
      seen = now;
      last = Clock::now();
    } else if (std::chrono::duration<double>(Clock::now() - last).count() > timeout_s) {
      throw RuntimeError(report.waiting_for() + ": nothing came within " +
                         std::to_string(timeout_s) + " s (is it still running?)");
    }
    if (stop != nullptr && stop->load()) {
      throw RuntimeError(report.waiting_for() + ": stopped");
    }
  }
}

void EventPump::close() {
  std::unique_lock<std::shared_mutex> shut(gate_->lock);
  gate_->target = nullptr;
}

// Whoever finds the pump busy leaves `again_` set; the holder looks at it after letting go of
// the lock, so an arrival during the last look is never left unhandled.
void EventPump::pump() {
  again_.store(true);
  do {
    std::unique_lock<std::mutex> lock(pump_lock_, std::try_to_lock);
    if (!lock.owns_lock()) {
      return;  // the holder will see again_
    }
    bool failed = false;
    while (!failed && again_.exchange(false)) {
      Advance a = Advance::kStepped;
      while ((a = advance_()) == Advance::kStepped) {
      }
      failed = a == Advance::kFailed;
    }
    const bool finished = failed || done_();
    lock.unlock();
    if (finished) {
      std::lock_guard<std::mutex> done(done_lock_);  // not lost between check and wait
      failed_ = failed_ || failed;
      done_cv_.notify_all();
      if (failed) {
        return;
      }
    }
  } while (again_.load());
}

}  // namespace coop::runtime
