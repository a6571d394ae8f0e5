#pragma once
// The simulator's lockstep driver: event driven, as the agents. Step k ends in the thread that
// delivers its last command, so no thread of the simulator wakes per step; the simulator runs
// at most a window of steps ahead of the recorder.

#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/simulator_step.hpp"

namespace coop::runtime {

class SimulatorLockstep {
 public:
  explicit SimulatorLockstep(SimulatorStep& step);
  /// Every step, or RuntimeError naming what stopped it.
  nlohmann::json run();

 private:
  using CommandInbox = LockstepInbox<SimulatorStep::CommandReader, codec::Command>;

  Advance advance() noexcept;
  bool takeCommands(std::uint64_t k) noexcept;
  std::string waitingFor() const;

  SimulatorStep& p_;
  std::vector<CommandInbox> inbox_;
  std::atomic<std::uint64_t> next_{0};      // the step whose commands are awaited
  std::atomic<std::uint64_t> recorded_{0};  // steps the recorder has written
  std::uint64_t window_ = 0;
  bool started_ = false;
};

}  // namespace coop::runtime
