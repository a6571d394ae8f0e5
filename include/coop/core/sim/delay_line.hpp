#pragma once
// A communication channel with a time-varying delay (section IV.B, case 3): each sample sent
// at t arrives at t + d(t), d(t) = mean + amplitude sin(2 pi t / period + phase), with period and
// phase drawn once per channel from a seeded generator, so runs are reproducible. With
// |d'(t)| < 1 samples never overtake each other; the receiver takes the newest arrived sample.
// Fixed capacity, no allocation after construction.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace coop {

struct DelaySpec {
  double mean_s = 0.0;
  double amplitude_s = 0.0;
  double min_period_s = 1.0;  // the channel's period is drawn uniformly in [min, max]
  double max_period_s = 1.0;
  std::uint64_t seed = 0;
};

/// Deterministic on every platform (std::uniform_real_distribution is not): SplitMix64.
inline double uniformFromSeed(std::uint64_t& state) noexcept {
  state += 0x9E3779B97F4A7C15ull;
  std::uint64_t z = state;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);  // [0, 1)
}

template <typename Sample>
class DelayLine {
 public:
  /// `channel` distinguishes the channels sharing one seed. capacity must cover the samples in
  /// flight: (mean + amplitude) / send period + 1, at least.
  DelayLine(const DelaySpec& spec, std::uint64_t channel, std::size_t capacity)
      : spec_(spec), buffer_(capacity) {
    std::uint64_t state = spec.seed ^ (0xD6E8FEB86659FD93ull * (channel + 1));
    period_s_ =
        spec.min_period_s + (spec.max_period_s - spec.min_period_s) * uniformFromSeed(state);
    phase_rad_ = 2.0 * M_PI * uniformFromSeed(state);
  }

  double delayAt(double send_time_s) const noexcept {
    if (spec_.amplitude_s == 0.0) {
      return spec_.mean_s;
    }
    return spec_.mean_s +
           spec_.amplitude_s * std::sin(2.0 * M_PI * send_time_s / period_s_ + phase_rad_);
  }

  /// Returns false when the buffer is full of samples still in flight (capacity too small).
  bool send(double send_time_s, const Sample& sample) noexcept {
    if (count_ == buffer_.size()) {
      return false;
    }
    Entry& e = buffer_[(head_ + count_) % buffer_.size()];
    e.arrival_s = send_time_s + delayAt(send_time_s);
    e.sample = sample;
    ++count_;
    return true;
  }

  /// Moves every sample that has arrived by `now` out of flight; returns the newest one, or
  /// nullptr when none has arrived yet. The returned sample stays valid until the next send.
  const Sample* receive(double now_s) noexcept {
    while (count_ > 0 && buffer_[head_].arrival_s <= now_s) {
      latest_ = buffer_[head_].sample;
      has_latest_ = true;
      head_ = (head_ + 1) % buffer_.size();
      --count_;
    }
    return has_latest_ ? &latest_ : nullptr;
  }

  double periodSeconds() const noexcept { return period_s_; }

 private:
  struct Entry {
    double arrival_s = 0.0;
    Sample sample{};
  };
  DelaySpec spec_;
  double period_s_ = 1.0;
  double phase_rad_ = 0.0;
  std::vector<Entry> buffer_;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
  Sample latest_{};
  bool has_latest_ = false;
};

}  // namespace coop
