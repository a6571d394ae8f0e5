#pragma once
// A node's real-time scheduling in real-time mode, from the scenario's realtime block: every
// thread that carries its samples (its loop, Fast DDS's receive, delivery and event threads)
// at the node's SCHED_FIFO priority and CPUs. Either the node's thread enters real time before
// its participant exists, so Fast DDS's threads inherit it (inherit), or each thread the
// participant started is set afterwards (set_after; always for an agent started with --rejoin,
// which joins a running carry). In lockstep nothing changes.
//
// In one process (every node a thread) only the node's own thread enters real time, once its
// participant exists; Fast DDS's threads stay at normal priority. There every sample goes
// from writer to reader by intraprocess delivery, on the writing node's thread, so Fast DDS's
// threads carry only discovery (but for a transport override or a secure set, which the run
// notes). At SCHED_FIFO they livelocked the process under load: Fast DDS 2.9.1's
// flow-controller thread (FlowControllerImpl::run) loops without sleeping while a writer waits
// to remove a sample and while another thread holds the writer's mutex, and two such threads at
// priority 70 held both cores while the threads they waited for could not run
// (docs/runtime.md, Design notes).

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
  /// One process: the thread leaves real time, so that a node made again on it (a stalled
  /// handshake starts over, runtime.cpp) gives its new participant's threads normal priority.
  ~NodeScheduling();
  NodeScheduling(const NodeScheduling&) = delete;
  NodeScheduling& operator=(const NodeScheduling&) = delete;
  /// {"sched_fifo", "mlockall", "priority", "participant_threads", "threads": [...]}.
  nlohmann::json report() const;

 private:
  void warn() const;

  bool active_;
  bool set_after_;
  bool loop_only_;  // one process: the node's thread only (see the top of this file)
  dds::ThreadScheduling scheduling_;
  std::string who_;
  std::set<pid_t> before_;
  dds::RealTimeSetup setup_;
};

}  // namespace coop::runtime
