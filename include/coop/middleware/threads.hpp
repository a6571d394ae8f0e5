#pragma once
// Real-time scheduling of whole processes' threads, Fast DDS's included. Fast DDS 2.9 has no
// QoS for the priority or affinity of its threads (2.13 added one); a new Linux thread inherits
// both from the thread that creates it. So a node either creates its participant from its
// real-time thread, or sets every thread the participant started, found in /proc/self/task.

#include <sys/types.h>

#include <set>
#include <string>
#include <vector>

namespace coop::dds {

/// How a thread should run: SCHED_FIFO at `priority` (1 .. 99), on `cpus` (empty: any CPU).
struct ThreadScheduling {
  int priority = 0;
  std::vector<int> cpus;
};

/// What the process could get for real-time work; warnings say what it could not.
struct RealTimeSetup {
  bool memory_locked = false;
  bool fifo_scheduling = false;
  bool affinity_set = false;
  std::vector<std::string> warnings;
};

/// Locks memory (mlockall) and moves the calling thread to `scheduling`. Never fails, but
/// reports what it could not do.
RealTimeSetup enterRealTime(const ThreadScheduling& scheduling);

/// Moves the calling thread back to SCHED_OTHER (what a thread that is about to create
/// Fast DDS threads it should not pass real time to needs). Memory stays locked.
void leaveRealTime() noexcept;

/// The ids of this process's threads now.
std::set<pid_t> processThreads();

/// Moves every thread of this process that is not in `before` to `scheduling`; returns how
/// many were moved, with a warning for each refusal in `setup`.
int scheduleNewThreads(const std::set<pid_t>& before, const ThreadScheduling& scheduling,
                       RealTimeSetup& setup);

/// One thread as /proc/<pid>/task/<tid>/stat shows it.
struct ThreadInfo {
  pid_t tid = 0;
  std::string name;
  int policy = 0;       // SCHED_OTHER 0, SCHED_FIFO 1, SCHED_RR 2 (field 41)
  int rt_priority = 0;  // 1 .. 99 for real-time policies, 0 otherwise (field 40)
  std::string cpus;     // the CPUs it may run on, as /proc shows them ("0-1", "1")
};
/// Every thread of process `pid` (0: this one); empty when it is gone.
std::vector<ThreadInfo> threadsOf(pid_t pid = 0);

/// This process's CPU time (user + system, every thread, the run time the kernel counts in
/// /proc/<pid>/task/*/schedstat) [s], peak resident set [KiB], and its threads' context
/// switches: voluntary ones (a thread blocked, and was woken later) and involuntary ones (a
/// thread was preempted).
struct ProcessUsage {
  double cpu_s = 0.0;
  long peak_rss_kib = 0;
  long voluntary_switches = 0;
  long involuntary_switches = 0;
};
ProcessUsage processUsage() noexcept;

}  // namespace coop::dds
