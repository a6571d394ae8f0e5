#pragma once
// Bounded-time execution: a periodic timer on absolute CLOCK_MONOTONIC deadlines and sample
// statistics that allocate only up front (threads.hpp holds the real-time scheduling).

#include <time.h>

#include <algorithm>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace coop::dds {

/// Samples of one quantity (e.g. wake-up jitter in microseconds); capacity reserved once, so
/// add() never allocates in the loop. Past capacity it keeps counting but stops storing.
class SampleStats {
 public:
  explicit SampleStats(std::size_t capacity) { samples_.reserve(capacity); }
  void add(double value) noexcept {
    ++count_;
    max_ = std::max(max_, value);
    if (samples_.size() < samples_.capacity()) {
      samples_.push_back(value);
    }
  }
  std::size_t count() const noexcept { return count_; }
  /// {"p50", "p99", "max", "count"} (after the run: sorts a copy).
  nlohmann::json summary() const;

 private:
  std::vector<double> samples_;
  std::size_t count_ = 0;
  double max_ = 0.0;
};

/// Latencies [us] in logarithmic bins of 2 % width from 1 us to about 100 s: fixed memory, no
/// allocation after construction, mergeable across readers and processes (the bins go into the
/// statistics files), percentiles within 2 %. Bin i holds [first * ratio^i, first * ratio^(i+1)).
class LatencyHistogram {
 public:
  static constexpr double kFirstUs = 1.0;
  static constexpr double kRatio = 1.02;
  static constexpr int kBins = 931;  // 1.02^931 * 1 us = 1e8 us

  LatencyHistogram() : bins_(kBins, 0) {}
  void add(double us) noexcept;
  void merge(const LatencyHistogram& other) noexcept;
  std::uint64_t count() const noexcept { return count_; }
  double max() const noexcept { return max_; }
  /// The q-quantile (0 .. 1): the geometric middle of its bin; 0 with no samples.
  double quantile(double q) const noexcept;
  /// {"p50", "p99", "max", "count"}.
  nlohmann::json summary() const;
  /// {"first_us", "ratio", "bins": {"<index>": count}} with index -1 for samples below first_us
  /// (negative ages of unsynchronized clocks among them); empty bins left out.
  nlohmann::json toJson() const;
  /// The inverse of toJson; throws std::invalid_argument on another bin layout.
  static LatencyHistogram fromJson(const nlohmann::json& j);

 private:
  std::vector<std::uint64_t> bins_;
  std::uint64_t below_ = 0;
  std::uint64_t count_ = 0;
  double max_ = 0.0;
};

/// Wakes at t0 + k period on CLOCK_MONOTONIC (absolute, so errors do not accumulate).
class PeriodicTimer {
 public:
  PeriodicTimer(double period_s, const timespec& start) noexcept;
  /// Sleeps until the next deadline; returns the wake-up lateness [s] (>= 0 normally).
  double waitNext() noexcept;
  /// The deadline of the current period [s on CLOCK_MONOTONIC].
  double currentDeadline() const noexcept;
  /// Moves the schedule: period k now starts at `start` + k period (k counts on).
  void rebase(const timespec& start) noexcept;
  /// The next wait is for period `index`.
  void seek(std::uint64_t index) noexcept { index_ = index; }

 private:
  std::int64_t period_ns_;
  std::int64_t start_ns_;
  std::uint64_t index_ = 0;
};

/// Seconds on CLOCK_MONOTONIC.
double monotonicSeconds() noexcept;
/// A start time `delay_s` from now on CLOCK_MONOTONIC.
timespec monotonicIn(double delay_s) noexcept;
/// The CLOCK_MONOTONIC time of a CLOCK_REALTIME instant [s] (both read now, on this host).
double monotonicOfWallClock(double wall_s) noexcept;
/// A CLOCK_MONOTONIC time [s] as a timespec.
timespec monotonicAt(double monotonic_s) noexcept;

}  // namespace coop::dds
