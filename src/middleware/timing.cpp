#include "coop/middleware/timing.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstring>

namespace coop::dds {
namespace {

std::int64_t toNs(const timespec& t) noexcept {
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000LL + t.tv_nsec;
}
timespec fromNs(std::int64_t ns) noexcept {
  timespec t{};
  t.tv_sec = static_cast<time_t>(ns / 1000000000LL);
  t.tv_nsec = static_cast<long>(ns % 1000000000LL);
  return t;
}

}  // namespace

nlohmann::json SampleStats::summary() const {
  std::vector<double> sorted = samples_;
  std::sort(sorted.begin(), sorted.end());
  auto at = [&](double q) {
    if (sorted.empty()) {
      return 0.0;
    }
    const auto index =
        static_cast<std::size_t>(std::floor(q * static_cast<double>(sorted.size() - 1)));
    return sorted[index];
  };
  return {{"p50", at(0.50)}, {"p99", at(0.99)}, {"max", max_}, {"count", count_}};
}

PeriodicTimer::PeriodicTimer(double period_s, const timespec& start) noexcept
    : period_ns_(static_cast<std::int64_t>(std::llround(period_s * 1e9))), start_ns_(toNs(start)) {}

double PeriodicTimer::waitNext() noexcept {
  const std::int64_t deadline = start_ns_ + static_cast<std::int64_t>(index_) * period_ns_;
  const timespec target = fromNs(deadline);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
  }
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  ++index_;
  return static_cast<double>(toNs(now) - deadline) * 1e-9;
}

double PeriodicTimer::currentDeadline() const noexcept {
  return static_cast<double>(start_ns_ +
                             static_cast<std::int64_t>(index_ == 0 ? 0 : index_ - 1) * period_ns_) *
         1e-9;
}

void PeriodicTimer::rebase(const timespec& start) noexcept {
  start_ns_ = toNs(start);
}

double monotonicSeconds() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<double>(toNs(now)) * 1e-9;
}

timespec monotonicIn(double delay_s) noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return fromNs(toNs(now) + static_cast<std::int64_t>(std::llround(delay_s * 1e9)));
}

double monotonicOfWallClock(double wall_s) noexcept {
  timespec wall{};
  clock_gettime(CLOCK_REALTIME, &wall);
  const double mono_now = monotonicSeconds();
  return wall_s - (static_cast<double>(toNs(wall)) * 1e-9 - mono_now);
}

timespec monotonicAt(double monotonic_s) noexcept {
  return fromNs(static_cast<std::int64_t>(std::llround(monotonic_s * 1e9)));
}

}  // namespace coop::dds
