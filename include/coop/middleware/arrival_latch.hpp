#pragma once
// One wake-up for samples from several readers: the readers' onData callbacks count arrivals,
// and a thread waiting for M of them is woken once, by the M-th, rather than by each. A node
// waiting for one sample from each of N writers in a period (the simulator's commands) then
// pays one wake-up of its own thread instead of N.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <limits>
#include <mutex>

namespace coop::dds {

class ArrivalLatch {
 public:
  /// From a reader's onData (Fast DDS's delivering thread): never blocks beyond the lock.
  void arrived() noexcept {
    bool wake = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++count_;
      wake = count_ >= target_;
    }
    if (wake) {
      woken_.notify_one();
    }
  }
  /// Samples counted so far.
  std::uint64_t count() const noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }
  /// Blocks up to timeout_s until count() reaches `target`; true when it did. One waiter.
  bool waitFor(std::uint64_t target, double timeout_s) noexcept {
    std::unique_lock<std::mutex> lock(mutex_);
    target_ = target;
    const bool reached = woken_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                         [&] { return count_ >= target; });
    target_ = kNobodyWaits;
    return reached;
  }

 private:
  static constexpr std::uint64_t kNobodyWaits = std::numeric_limits<std::uint64_t>::max();
  mutable std::mutex mutex_;
  std::condition_variable woken_;
  std::uint64_t count_ = 0;
  std::uint64_t target_ = kNobodyWaits;
};

}  // namespace coop::dds
