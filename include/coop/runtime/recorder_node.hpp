#pragma once
// The recorder node: a run into the run folder of the in-process run, from the plant status
// alone (recorder_step.hpp), run by its mode's driver: every step in order in lockstep
// (recorder_lockstep.hpp), each status that arrives in real time (recorder_realtime.hpp). The
// run's statistics are the same in both.

#include <nlohmann/json.hpp>
#include <optional>

#include "coop/runtime/recorder_lockstep.hpp"
#include "coop/runtime/recorder_realtime.hpp"
#include "coop/runtime/recorder_step.hpp"

namespace coop::runtime {

class RecorderNode {
 public:
  RecorderNode(const Scenario& s, const Options& o);
  void connect() { step_.connect(); }
  /// Records every step and writes the run folder; returns its summary.
  nlohmann::json run();

 private:
  RecorderStep step_;
  std::optional<RecorderLockstep> lockstep_;  // the driver of the options' mode
  std::optional<RecorderRealTime> realtime_;
};

}  // namespace coop::runtime
