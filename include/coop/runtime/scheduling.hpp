#pragma once
// A node's real-time scheduling in real-time mode, from the scenario's realtime block: every
// thread that carries its samples (its loop, Fast DDS's receive, delivery and event threads)
// at the node's SCHED_FIFO priority and CPUs. Either the node's thread enters real time before
// its participant exists, so Fast DDS's threads inherit it (inherit), or each thread the
// participant started is set afterwards (set_after; always for an agent started with --rejoin,
// which joins a running carry). In lockstep nothing changes.

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/threads.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {

enum class NodeRole { kSimulator, kAgent, kRecorder };

class NodeScheduling {
 public:
  /// Call before the node's participant exists. Throws RuntimeError for set_after in one
  /// process, where other nodes' threads could not be told apart.
  NodeScheduling(const Scenario& s, const Options& o, NodeRole role, std::string who);
  /// Call once the participant and its endpoints exist.
  void participantReady();
  /// {"sched_fifo", "mlockall", "priority", "participant_threads", "threads": [...]}.
  nlohmann::json report() const;

 private:
  void warn() const;

  bool active_;
  bool set_after_;
  dds::ThreadScheduling scheduling_;
  std::string who_;
  std::set<pid_t> before_;
  dds::RealTimeSetup setup_;
};

}  // namespace coop::runtime
