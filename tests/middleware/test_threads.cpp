// Real-time scheduling of threads, read back from /proc as a user would check it: the calling
// thread's priority and CPUs, and threads started before that are moved afterwards.

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "coop/middleware/threads.hpp"

namespace coop::dds {
namespace {

pid_t myTid() {
  return static_cast<pid_t>(syscall(SYS_gettid));
}

ThreadInfo find(pid_t tid) {
  for (const ThreadInfo& t : threadsOf(0)) {
    if (t.tid == tid) {
      return t;
    }
  }
  return {};
}

TEST(Threads, EnterRealTimeSetsPriorityAndCpusOfTheCallingThread) {
  ThreadInfo seen;
  RealTimeSetup setup;
  std::thread worker([&] {
    setup = enterRealTime({11, {0}});
    seen = find(myTid());
  });
  worker.join();
  if (!setup.fifo_scheduling) {
    GTEST_SKIP() << "SCHED_FIFO is not permitted here: " << setup.warnings.front();
  }
  EXPECT_EQ(seen.policy, SCHED_FIFO);
  EXPECT_EQ(seen.rt_priority, 11);
  EXPECT_EQ(seen.cpus, "0");
  EXPECT_TRUE(setup.affinity_set);
}

TEST(Threads, ScheduleNewThreadsMovesOnlyThreadsStartedAfterTheSnapshot) {
  const std::set<pid_t> before = processThreads();
  std::atomic<pid_t> started{0};
  std::atomic<bool> done{false};
  std::thread later([&] {
    started = myTid();
    while (!done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  while (started == 0) {
    std::this_thread::yield();
  }
  RealTimeSetup setup;
  setup.fifo_scheduling = true;
  const int moved = scheduleNewThreads(before, {12, {}}, setup);
  const ThreadInfo moved_thread = find(started);
  const ThreadInfo me = find(myTid());
  done = true;
  later.join();
  if (!setup.fifo_scheduling) {
    GTEST_SKIP() << "SCHED_FIFO is not permitted here";
  }
  EXPECT_EQ(moved, 1);
  EXPECT_EQ(moved_thread.policy, SCHED_FIFO);
  EXPECT_EQ(moved_thread.rt_priority, 12);
  EXPECT_EQ(me.policy, SCHED_OTHER) << "a thread of the snapshot was moved";
}

}  // namespace
}  // namespace coop::dds
