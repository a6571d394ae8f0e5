#pragma once
// An agent node: one arm's controller between its inputs and its command (agent_step.hpp),
// run by its mode's driver: event driven in lockstep (agent_lockstep.hpp), a periodic thread in
// real time (agent_realtime.hpp). The run's statistics and the shutdown are the same in both.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>

#include "coop/runtime/agent_lockstep.hpp"
#include "coop/runtime/agent_realtime.hpp"
#include "coop/runtime/agent_step.hpp"

namespace coop::runtime {

class AgentNode {
 public:
  /// Agent `agent` (0-based). Throws RuntimeError when the scenario has no such agent.
  AgentNode(const Scenario& s, const Options& o, std::size_t agent);
  void connect() { step_.connect(); }
  nlohmann::json run();

 private:
  AgentStep step_;
  std::optional<AgentLockstep> lockstep_;  // the driver of the options' mode
  std::optional<AgentRealTime> realtime_;
};

}  // namespace coop::runtime
