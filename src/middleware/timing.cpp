#include "coop/middleware/timing.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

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

void LatencyHistogram::add(double us) noexcept {
  ++count_;
  max_ = count_ == 1 ? us : std::max(max_, us);
  if (!(us >= kFirstUs)) {  // also NaN
    ++below_;
    return;
  }
  const int bin = static_cast<int>(std::floor(std::log(us / kFirstUs) / std::log(kRatio)));
  ++bins_[static_cast<std::size_t>(std::min(bin, kBins - 1))];
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    bins_[i] += other.bins_[i];
  }
  below_ += other.below_;
  max_ = count_ == 0 ? other.max_ : (other.count_ == 0 ? max_ : std::max(max_, other.max_));
  count_ += other.count_;
}

double LatencyHistogram::quantile(double q) const noexcept {
  if (count_ == 0) {
    return 0.0;
  }
  // The sample of rank floor(q (count - 1)), counted from the lowest bin.
  const auto rank = static_cast<std::uint64_t>(std::floor(q * static_cast<double>(count_ - 1)));
  if (rank < below_) {
    return 0.0;
  }
  std::uint64_t seen = below_;
  for (int i = 0; i < kBins; ++i) {
    seen += bins_[static_cast<std::size_t>(i)];
    if (rank < seen) {
      return std::min(max_, kFirstUs * std::pow(kRatio, i + 0.5));
    }
  }
  return max_;
}

nlohmann::json LatencyHistogram::summary() const {
  return {{"p50", quantile(0.50)}, {"p99", quantile(0.99)}, {"max", max_}, {"count", count_}};
}

nlohmann::json LatencyHistogram::toJson() const {
  nlohmann::json bins = nlohmann::json::object();
  if (below_ > 0) {
    bins["-1"] = below_;
  }
  for (int i = 0; i < kBins; ++i) {
    if (bins_[static_cast<std::size_t>(i)] > 0) {
      bins[std::to_string(i)] = bins_[static_cast<std::size_t>(i)];
    }
  }
  return {{"first_us", kFirstUs}, {"ratio", kRatio}, {"max_us", max_}, {"bins", bins}};
}

LatencyHistogram LatencyHistogram::fromJson(const nlohmann::json& j) {
  if (j.at("first_us").get<double>() != kFirstUs || j.at("ratio").get<double>() != kRatio) {
    throw std::invalid_argument("latency histogram with another bin layout");
  }
  LatencyHistogram h;
  for (const auto& [key, value] : j.at("bins").items()) {
    const int bin = std::stoi(key);
    const auto n = value.get<std::uint64_t>();
    if (bin < -1 || bin >= kBins) {
      throw std::invalid_argument("latency histogram bin " + key + " out of range");
    }
    (bin < 0 ? h.below_ : h.bins_[static_cast<std::size_t>(bin)]) += n;
    h.count_ += n;
  }
  h.max_ = j.at("max_us").get<double>();
  return h;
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
