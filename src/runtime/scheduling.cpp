#include "coop/runtime/scheduling.hpp"

#include <sched.h>

#include <cstdio>

namespace coop::runtime {
namespace {

dds::ThreadScheduling schedulingOf(const Scenario::RealTime& rt, NodeRole role) {
  switch (role) {
    case NodeRole::kSimulator:
      return {rt.simulator_priority, rt.simulator_cpus};
    case NodeRole::kAgent:
      return {rt.agent_priority, rt.agent_cpus};
    case NodeRole::kRecorder:
      break;
  }
  return {rt.recorder_priority, rt.recorder_cpus};
}

const char* policyName(int policy) {
  return policy == SCHED_FIFO ? "SCHED_FIFO" : policy == SCHED_RR ? "SCHED_RR" : "SCHED_OTHER";
}

}  // namespace

NodeScheduling::NodeScheduling(const Scenario& s, const Options& o, NodeRole role, std::string who)
    : active_(o.mode == Mode::kRealTime),
      // An agent joining a running carry sets up at normal priority (set_after): its start
      // (mlockall's prefault, the participant's segments) at SCHED_FIFO took a core from the
      // running nodes for about 20 ms, and they sent their safe torque.
      set_after_(s.realtime.participant_threads == Scenario::RealTime::ThreadPriority::kSetAfter ||
                 o.rejoin),
      loop_only_(o.in_one_process),
      scheduling_(schedulingOf(s.realtime, role)),
      who_(std::move(who)) {
  if (!active_) {
    return;
  }
  if (set_after_) {
    if (o.in_one_process) {
      throw RuntimeError(s.path +
                         ": realtime.participant_threads: set_after needs a process per node "
                         "(in one process the nodes' threads cannot be told apart); use inherit");
    }
    before_ = dds::processThreads();
  } else if (!loop_only_) {
    setup_ = dds::enterRealTime(scheduling_);
    warn();
  }
}

void NodeScheduling::participantReady() {
  if (!active_ || (!set_after_ && !loop_only_)) {
    return;
  }
  setup_ = dds::enterRealTime(scheduling_);
  if (set_after_) {
    dds::scheduleNewThreads(before_, scheduling_, setup_);
  }
  warn();
}

NodeScheduling::~NodeScheduling() {
  if (active_ && loop_only_) {
    dds::leaveRealTime();
  }
}

void NodeScheduling::warn() const {
  for (const std::string& w : setup_.warnings) {
    std::fprintf(stderr, "%s: warning: %s\n", who_.c_str(), w.c_str());
  }
}

nlohmann::json NodeScheduling::report() const {
  nlohmann::json threads = nlohmann::json::array();
  for (const dds::ThreadInfo& t : dds::threadsOf(0)) {
    threads.push_back({{"tid", t.tid},
                       {"name", t.name},
                       {"policy", policyName(t.policy)},
                       {"priority", t.rt_priority},
                       {"cpus", t.cpus}});
  }
  return {{"sched_fifo", setup_.fifo_scheduling},
          {"mlockall", setup_.memory_locked},
          {"priority", scheduling_.priority},
          {"participant_threads", loop_only_   ? "normal_priority"
                                  : set_after_ ? "set_after"
                                               : "inherit"},
          {"threads", threads}};
}

}  // namespace coop::runtime
