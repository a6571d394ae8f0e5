#include "coop/middleware/threads.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace coop::dds {
namespace {

bool fillCpuSet(const std::vector<int>& cpus, cpu_set_t& set) {
  CPU_ZERO(&set);
  for (int c : cpus) {
    if (c < 0 || c >= CPU_SETSIZE) {
      return false;
    }
    CPU_SET(static_cast<std::size_t>(c), &set);
  }
  return true;
}

std::string cpuText(const std::vector<int>& cpus) {
  std::string t;
  for (int c : cpus) {
    t += (t.empty() ? "" : ",") + std::to_string(c);
  }
  return t;
}

// Applies `scheduling` to thread `tid` (0: the calling one) and says what failed.
void scheduleThread(pid_t tid, const ThreadScheduling& scheduling, RealTimeSetup& setup) {
  const std::string who =
      tid == 0 ? std::string("the loop thread") : "thread " + std::to_string(tid);
  sched_param param{};
  param.sched_priority = scheduling.priority;
  if (sched_setscheduler(tid, SCHED_FIFO, &param) != 0) {
    setup.fifo_scheduling = false;
    setup.warnings.push_back("SCHED_FIFO " + std::to_string(scheduling.priority) + " refused for " +
                             who + " (" + std::strerror(errno) +
                             "): it runs at normal priority and its jitter will be larger; run "
                             "as root or grant CAP_SYS_NICE");
  }
  if (!scheduling.cpus.empty()) {
    cpu_set_t set;
    if (!fillCpuSet(scheduling.cpus, set) || sched_setaffinity(tid, sizeof(set), &set) != 0) {
      setup.affinity_set = false;
      setup.warnings.push_back("CPU affinity [" + cpuText(scheduling.cpus) + "] refused for " +
                               who + " (" + std::strerror(errno) +
                               "): does this machine have those CPUs?");
    }
  }
}

}  // namespace

RealTimeSetup enterRealTime(const ThreadScheduling& scheduling) {
  RealTimeSetup setup;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    setup.memory_locked = true;
  } else {
    setup.warnings.push_back(
        std::string("mlockall failed (") + std::strerror(errno) +
        "): page faults may stall the loop; run as root or raise RLIMIT_MEMLOCK");
  }
  setup.fifo_scheduling = true;
  setup.affinity_set = !scheduling.cpus.empty();
  scheduleThread(0, scheduling, setup);
  return setup;
}

void leaveRealTime() noexcept {
  sched_param param{};
  param.sched_priority = 0;
  sched_setscheduler(0, SCHED_OTHER, &param);  // a refusal leaves the thread as it was
}

std::set<pid_t> processThreads() {
  std::set<pid_t> tids;
  for (const ThreadInfo& t : threadsOf(0)) {
    tids.insert(t.tid);
  }
  return tids;
}

int scheduleNewThreads(const std::set<pid_t>& before, const ThreadScheduling& scheduling,
                       RealTimeSetup& setup) {
  int moved = 0;
  for (pid_t tid : processThreads()) {
    if (before.count(tid) == 0) {
      scheduleThread(tid, scheduling, setup);
      ++moved;
    }
  }
  return moved;
}

std::vector<ThreadInfo> threadsOf(pid_t pid) {
  std::vector<ThreadInfo> threads;
  const std::string dir =
      pid == 0 ? std::string("/proc/self/task") : "/proc/" + std::to_string(pid) + "/task";
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator(dir, ec)) {
    std::ifstream in(task.path() / "stat");
    std::string line;
    if (!std::getline(in, line)) {
      continue;  // the thread ended meanwhile
    }
    // The name (field 2) is in parentheses and may hold spaces: fields count from its end.
    const std::size_t open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) {
      continue;
    }
    ThreadInfo t;
    t.tid = static_cast<pid_t>(std::stol(line.substr(0, open)));
    t.name = line.substr(open + 1, close - open - 1);
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    for (int number = 3; rest >> field; ++number) {
      if (number == 40) {
        t.rt_priority = std::stoi(field);
      } else if (number == 41) {
        t.policy = std::stoi(field);
        break;
      }
    }
    std::ifstream status(task.path() / "status");
    for (std::string entry; std::getline(status, entry);) {
      if (entry.rfind("Cpus_allowed_list:", 0) == 0) {
        t.cpus = entry.substr(entry.find_first_not_of(" \t", 18));
      }
    }
    threads.push_back(t);
  }
  return threads;
}

ProcessUsage processUsage() noexcept {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return {seconds(u.ru_utime) + seconds(u.ru_stime), u.ru_maxrss,  // ru_maxrss is in KiB
          u.ru_nvcsw, u.ru_nivcsw};
}

}  // namespace coop::dds
