#include "coop/runtime/agent_node.hpp"

#include "coop/runtime/middleware_report.hpp"

namespace coop::runtime {

AgentNode::AgentNode(const Scenario& s, const Options& o, std::size_t agent) : step_(s, o, agent) {
  if (o.mode == Mode::kLockstep) {
    lockstep_.emplace(step_);
  } else {
    realtime_.emplace(step_);
  }
  step_.scheduling.participantReady();
}

nlohmann::json AgentNode::run() {
  const dds::ProcessUsage usage_at_start = dds::processUsage();
  const double start_s = dds::monotonicSeconds();
  nlohmann::json stats = lockstep_ ? lockstep_->run() : realtime_->run();
  step_.participant.closeReaders();  // before the simulator leaves (Participant::closeReaders)
  step_.lingerForReaders();
  stats["agent"] = step_.i + 1;
  stats["state_one_way_us"] = step_.state_latency.summary();
  stats["middleware"] =
      nodeMiddlewareReport(step_.participant, usage_at_start, dds::monotonicSeconds() - start_s,
                           step_.total, step_.o.in_one_process);
  return stats;
}

}  // namespace coop::runtime
