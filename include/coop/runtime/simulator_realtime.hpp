#pragma once
// The simulator's real-time driver: steps on the clock, takes the commands that come within
// each step's answer window, and holds, then replaces, those that come late (CommandHold: the
// in-process rule). It watches every other node and goes on without a lost one (docs/faults.md).

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/middleware/arrival_latch.hpp"
#include "coop/runtime/peer_watch.hpp"
#include "coop/runtime/simulator_step.hpp"

namespace coop::runtime {

class SimulatorRealTime {
 public:
  explicit SimulatorRealTime(SimulatorStep& step);
  /// Every step on the clock, or RuntimeError when the plant's state is no longer finite.
  nlohmann::json run();
  bool recorderLost() const noexcept { return recorder_watched_.watch.lost(); }

 private:
  void step(std::size_t k, double period_start_s) noexcept;
  void collectCommands(std::uint64_t k, double answer_by_s) noexcept;
  void takeCommands(std::size_t i, std::uint64_t k, double published_s) noexcept;
  void watchPeers(std::uint64_t k) noexcept;
  void printLosses() const;
  nlohmann::json peerReport() const;
  nlohmann::json report() const;

  SimulatorStep& p_;
  msg::JointTorqueCommandMsg command_msg_;
  codec::Command command_;  // sized once for the run's arm: what a command decodes into
  dds::SampleStats jitter_;
  dds::SampleStats compute_;
  std::vector<std::uint64_t> safe_steps_;
  std::vector<std::uint64_t> in_period_;  // step k's command taken inside step k's window
  std::vector<std::uint64_t> rejected_;   // commands the codec refused (kept the last good)
  std::vector<std::uint64_t> ahead_;      // commands for a step not yet begun, dropped
  std::uint64_t overruns_ = 0;
  // Every agent's command reader counts here; shared with the readers' callbacks, which Fast DDS
  // may still call while this node is destroyed.
  std::shared_ptr<dds::ArrivalLatch> commands_arrived_ = std::make_shared<dds::ArrivalLatch>();
  // The other nodes (peer_watch.hpp): each agent by its commands, the recorder by its heartbeat
  // on the progress topic. The run goes on without them; each one's losses are reported
  // (LossRecord).
  struct Watched {
    std::string node;
    PeerWatch watch;
    LossRecord record;
    std::int64_t released_step = -1;  // the release variant: when the arm let go
  };
  std::vector<Watched> agents_watched_;
  Watched recorder_watched_;
};

}  // namespace coop::runtime
