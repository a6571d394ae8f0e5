#pragma once
// The simulator node: the plant, the leader's desired object and the external force
// (simulator_step.hpp), run by its mode's driver: each step ends when the last command arrives
// in lockstep (simulator_lockstep.hpp); in real time it steps on the clock and holds, then
// replaces, commands that come late (simulator_realtime.hpp). The run's statistics and the
// shutdown are the same in both.

#include <nlohmann/json.hpp>
#include <optional>

#include "coop/runtime/simulator_lockstep.hpp"
#include "coop/runtime/simulator_realtime.hpp"
#include "coop/runtime/simulator_step.hpp"

namespace coop::runtime {

class SimulatorNode {
 public:
  /// Real-time scheduling, participant and endpoints; throws RuntimeError / ProfileError.
  SimulatorNode(const Scenario& s, const Options& o);
  /// Discovery and the ready handshake: returns when every node is there.
  void connect() { step_.connect(); }
  /// Runs every step in the options' mode and returns the node's statistics.
  nlohmann::json run();

 private:
  SimulatorStep step_;
  std::optional<SimulatorLockstep> lockstep_;  // the driver of the options' mode
  std::optional<SimulatorRealTime> realtime_;
};

}  // namespace coop::runtime
