#pragma once
// An agent's lockstep driver: event driven. Step k runs when the simulator's state of step k
// and every neighbour's reference up to step k - 1 are in, as the in-process loop delivers
// them; a missing or malformed input stops the run, naming the topic and the step.

#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "coop/runtime/agent_step.hpp"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"

namespace coop::runtime {

class AgentLockstep {
 public:
  explicit AgentLockstep(AgentStep& step);
  /// Every step, or RuntimeError naming what stopped it.
  nlohmann::json run();

 private:
  Advance advance() noexcept;
  StepInput takeNeighbours(std::uint64_t k) noexcept;
  std::string waitingFor() const;

  AgentStep& a_;
  LockstepInbox<AgentStep::StateReader, codec::AgentInputs> state_inbox_;
  std::vector<LockstepInbox<AgentStep::NeighbourReader, NeighbourSample>> neighbour_inbox_;
  std::vector<std::int64_t> newest_;  // newest step heard per neighbour
  std::atomic<int> awaited_{-1};      // the neighbour whose reference holds the step, or -1
  std::atomic<std::size_t> next_{0};  // the step to compute
};

}  // namespace coop::runtime
