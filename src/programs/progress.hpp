#pragma once
// Progress of a long run on stderr, shared by `coop run`, `coop launch` and coop_recorder.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace coop::programs {

// A one-line progress report on a terminal, a line per 10 % otherwise (logs stay short).
class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  Progress(std::string name, double duration_s, bool quiet)
      : name_(std::move(name)),
        duration_(duration_s),
        quiet_(quiet),
        tty_(isatty(STDERR_FILENO) != 0),
        start_(Clock::now()),
        last_(start_) {}

  void update(double t_s) {
    if (quiet_) {
      return;
    }
    const auto now = Clock::now();
    const int decile = static_cast<int>(10.0 * t_s / duration_);
    const bool due = tty_ ? now - last_ > std::chrono::milliseconds(200) : decile > last_decile_;
    if (!due) {
      return;
    }
    last_ = now;
    last_decile_ = decile;
    const double wall = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "%s[%s] t = %6.2f / %.2f s (%3.0f %%), %.1fx real time%s",
                 tty_ ? "\r" : "", name_.c_str(), t_s, duration_, 100.0 * t_s / duration_,
                 wall > 0 ? t_s / wall : 0.0, tty_ ? "" : "\n");
    std::fflush(stderr);
  }
  void done() {
    if (!quiet_ && tty_) {
      std::fprintf(stderr, "\n");
    }
  }

 private:
  std::string name_;
  double duration_;
  bool quiet_;
  bool tty_;
  Clock::time_point start_, last_;
  int last_decile_ = -1;
};

}  // namespace coop::programs
