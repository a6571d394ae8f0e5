#include "coop/runtime/recorder_realtime.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace coop::runtime {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

RecorderRealTime::RecorderRealTime(RecorderStep& step)
    : p_(step), plant_status_(step.n, step.s.jointCount()) {}

// Before every agent's first command is in there is nothing to record.
bool RecorderRealTime::everyCommandGiven() const noexcept {
  return std::all_of(plant_status_.command_given.begin(), plant_status_.command_given.end(),
                     [](std::uint8_t given) { return given != 0; });
}

// Ten times a second: the simulator finds a lost recorder by this silence (docs/faults.md,
// Recorder lost); nothing waits on it in real time.
void RecorderRealTime::heartbeat(std::size_t k) noexcept {
  if (k >= next_heartbeat_) {
    p_.sayProgress(k);
    next_heartbeat_ = k + static_cast<std::size_t>(std::ceil(0.1 * p_.s.control_rate_hz));
  }
}

// A row per plant status that arrives; a status a best-effort profile lost is absent. The run
// ends with the simulator's last step, or when the simulator has gone (its status writer
// unmatched) or fell silent for the step timeout.
void RecorderRealTime::run() {
  auto last_status = Clock::now();
  for (;;) {
    if (p_.o.stopRequested()) {
      throw RuntimeError("recorder: stopped");
    }
    if (p_.status.take(status_msg_) != dds::TakeStatus::kTaken) {
      const double silent = std::chrono::duration<double>(Clock::now() - last_status).count();
      if (silent > p_.o.step_timeout_s || p_.status.matched() == 0) {
        break;
      }
      p_.status.waitForData(0.01);
      continue;
    }
    const auto k = static_cast<std::size_t>(status_msg_.header().sequence());
    if (!codec::keepTaken(p_.status, codec::decodePlantStatus(status_msg_, plant_status_),
                          status_msg_.header(), 0, p_.total, p_.rejected)) {
      continue;
    }
    last_status = Clock::now();
    if (everyCommandGiven()) {
      p_.record(plant_status_, k);
    }
    heartbeat(k);
    if (k + 1 >= p_.total) {
      break;
    }
  }
}

}  // namespace coop::runtime
