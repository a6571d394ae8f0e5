#pragma once
// The recorder's real-time driver: a row per plant status that arrives, and a heartbeat on the
// progress topic by which the simulator finds a lost recorder (docs/faults.md, Recorder lost).

#include <cstddef>

#include "coop/runtime/recorder_step.hpp"

namespace coop::runtime {

class RecorderRealTime {
 public:
  explicit RecorderRealTime(RecorderStep& step);
  /// Until the simulator's last step, or until the simulator has gone or fell silent.
  void run();

 private:
  bool everyCommandGiven() const noexcept;
  void heartbeat(std::size_t k) noexcept;

  RecorderStep& p_;
  msg::PlantStatusMsg status_msg_;
  codec::PlantStatus plant_status_;
  std::size_t next_heartbeat_ = 0;  // the next step to write progress at
};

}  // namespace coop::runtime
