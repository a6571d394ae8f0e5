#include "coop/runtime/simulator_node.hpp"

#include <chrono>

#include "coop/runtime/middleware_report.hpp"

namespace coop::runtime {

SimulatorNode::SimulatorNode(const Scenario& s, const Options& o) : step_(s, o) {
  if (o.mode == Mode::kLockstep) {
    lockstep_.emplace(step_);
  } else {
    realtime_.emplace(step_);
  }
  step_.scheduling.participantReady();
}

nlohmann::json SimulatorNode::run() {
  const dds::ProcessUsage usage_at_start = dds::processUsage();
  const auto start = std::chrono::steady_clock::now();
  nlohmann::json stats = lockstep_ ? lockstep_->run() : realtime_->run();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  step_.finishWrites(realtime_ && realtime_->recorderLost());
  stats["steps"] = step_.total;
  stats["wall_time_s"] = wall;
  stats["real_time_factor"] = static_cast<double>(step_.total) * step_.s.controlPeriod() / wall;
  stats.update(step_.latencyStats());
  stats["middleware"] = nodeMiddlewareReport(step_.participant, usage_at_start, wall, step_.total,
                                             step_.o.in_one_process);
  return stats;
}

}  // namespace coop::runtime
