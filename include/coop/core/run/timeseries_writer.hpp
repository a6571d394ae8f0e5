#pragma once
// timeseries.csv, written off the step path. A step hands its record over by copy into a batch
// sized once; a thread of the writer's own formats the batches and writes them. Formatting and
// writing the rows cost about a fifth of an in-process step (docs/benchmarks.md), and a
// real-time recorder's loop should not wait on the disk.

#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/scenario.hpp"

namespace coop {

class TimeseriesWriter {
 public:
  /// Opens `path` and writes the header of the columns scripts/run_folder.json declares. Throws
  /// std::runtime_error naming the path when it cannot be written.
  TimeseriesWriter(const Scenario& scenario, const std::string& path);
  /// Ends the thread; what was not finished is written first.
  ~TimeseriesWriter();
  TimeseriesWriter(const TimeseriesWriter&) = delete;
  TimeseriesWriter& operator=(const TimeseriesWriter&) = delete;

  /// Queues one step's row. Allocates nothing once the batches are full-sized (the first
  /// batch's worth of steps); waits only when the disk is a whole batch behind.
  void push(const StepRecord& step);
  /// Writes every queued row, ends the thread and closes the file. Throws std::runtime_error
  /// naming the path when a write failed (a full disk).
  void finish();

 private:
  void run();
  void handOver(std::unique_lock<std::mutex>& lock);
  void writeRow(const StepRecord& step);
  void append(double value);
  void stop() noexcept;

  const Scenario& scenario_;
  std::string path_;
  std::FILE* csv_ = nullptr;
  std::string line_;  // the writer thread's row buffer

  // The batch the steps fill, and the one the thread writes; swapped under the mutex.
  std::vector<StepRecord> filling_;
  std::size_t filling_count_ = 0;
  std::vector<StepRecord> writing_;
  std::size_t writing_count_ = 0;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool batch_waiting_ = false;  // writing_ holds rows the thread has not written yet
  bool ending_ = false;
  bool failed_ = false;
  std::thread thread_;
};

}  // namespace coop
