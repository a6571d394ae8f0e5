// The machine's own costs that set the DDS runtime's floor (README, Benchmarks of the runtime):
// one system call, a wake-up hand-off between two threads through a condition variable (what
// a blocking reader pays per sample) and the same hand-off by spinning (what nothing here can
// use: Fast DDS's receive threads block). No DDS, no project code.

#include <benchmark/benchmark.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace {

void BM_Syscall(benchmark::State& state) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(syscall(SYS_gettid));
  }
}
BENCHMARK(BM_Syscall);

// One iteration: wake the other thread and wait to be woken back (two hand-offs).
void BM_CondvarRoundTrip(benchmark::State& state) {
  std::mutex lock;
  std::condition_variable cv;
  int turn = 0;  // 1: the echo thread's turn, 0: ours, -1: stop
  std::thread echo([&] {
    std::unique_lock<std::mutex> l(lock);
    for (;;) {
      cv.wait(l, [&] { return turn != 0; });
      if (turn < 0) {
        return;
      }
      turn = 0;
      cv.notify_one();
    }
  });
  for (auto _ : state) {
    std::unique_lock<std::mutex> l(lock);
    turn = 1;
    cv.notify_one();
    cv.wait(l, [&] { return turn == 0; });
  }
  {
    std::lock_guard<std::mutex> l(lock);
    turn = -1;
  }
  cv.notify_one();
  echo.join();
}
BENCHMARK(BM_CondvarRoundTrip)->UseRealTime();

void BM_SpinRoundTrip(benchmark::State& state) {
  std::atomic<int> turn{0};
  std::thread echo([&] {
    for (;;) {
      int t;
      while ((t = turn.load(std::memory_order_acquire)) == 0) {
      }
      if (t < 0) {
        return;
      }
      turn.store(0, std::memory_order_release);
    }
  });
  for (auto _ : state) {
    turn.store(1, std::memory_order_release);
    while (turn.load(std::memory_order_acquire) != 0) {
    }
  }
  turn.store(-1);
  echo.join();
}
BENCHMARK(BM_SpinRoundTrip)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
