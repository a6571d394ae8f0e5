#include "coop/runtime/recorder_node.hpp"

#include <chrono>

#include "coop/runtime/middleware_report.hpp"

namespace coop::runtime {

RecorderNode::RecorderNode(const Scenario& s, const Options& o) : step_(s, o) {
  if (o.mode == Mode::kLockstep) {
    lockstep_.emplace(step_);
  } else {
    realtime_.emplace(step_);
  }
  step_.scheduling.participantReady();
}

nlohmann::json RecorderNode::run() {
  step_.open();
  const dds::ProcessUsage usage_at_start = dds::processUsage();
  const auto start = std::chrono::steady_clock::now();
  if (lockstep_) {
    lockstep_->run();
  } else {
    realtime_->run();
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json extra{{"mode", lockstep_ ? "lockstep_dds" : "realtime_dds"},
                       {"profile", step_.o.profiles.name},
                       {"steps_recorded", step_.written},
                       {"steps_expected", step_.total},
                       {"stale_command_steps", step_.stale_commands},
                       {"samples_rejected", step_.rejected}};
  if (realtime_) {
    extra["recorder_scheduling"] = step_.scheduling.report();
  }
  extra["recorder_middleware"] = nodeMiddlewareReport(step_.participant, usage_at_start, wall,
                                                      step_.total, step_.o.in_one_process);
  return step_.recorder->finish(wall, extra);
}

}  // namespace coop::runtime
