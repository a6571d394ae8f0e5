#pragma once
// The recorder's lockstep driver: every step's plant status, in order, polled from the
// recorder's own thread. The recorder is part of the lockstep barrier: the simulator runs at
// most a window ahead of the progress it says.

#include <atomic>
#include <cstdint>
#include <string>

#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/recorder_step.hpp"

namespace coop::runtime {

class RecorderLockstep {
 public:
  explicit RecorderLockstep(RecorderStep& step);
  /// Every step, or RuntimeError naming what stopped it.
  void run();

 private:
  Advance advance() noexcept;
  std::string waitingFor() const;

  RecorderStep& p_;
  LockstepInbox<RecorderStep::StatusReader, codec::PlantStatus> inbox_;
  std::atomic<std::size_t> next_{0};  // the step whose status is awaited
  std::uint64_t progress_stride_ = 1;
  std::string fault_;
};

}  // namespace coop::runtime
