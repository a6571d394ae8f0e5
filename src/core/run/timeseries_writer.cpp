#include "coop/core/run/timeseries_writer.hpp"

#include <charconv>
#include <stdexcept>

#include "coop/core/run/run_folder.hpp"

namespace coop {
namespace {

// Steps per batch: 256 rows are about 0.4 MB of text for three arms, a few writes each.
constexpr std::size_t kBatchSteps = 256;

}  // namespace

TimeseriesWriter::TimeseriesWriter(const Scenario& scenario, const std::string& path)
    : scenario_(scenario), path_(path) {
  csv_ = std::fopen(path_.c_str(), "w");
  if (csv_ == nullptr) {
    throw std::runtime_error(path_ + ": cannot be written");
  }
  // The columns scripts/run_folder.json declares; writeRow appends the values in that order.
  std::string h;
  for (const std::string& column :
       timeseriesColumns(scenario_.agentCount(), scenario_.jointCount())) {
    h += (h.empty() ? "" : ",") + column;
  }
  h += "\n";
  std::fputs(h.c_str(), csv_);
  filling_.reserve(kBatchSteps);
  writing_.reserve(kBatchSteps);
  thread_ = std::thread([this] { run(); });
}

TimeseriesWriter::~TimeseriesWriter() {
  stop();
  if (csv_ != nullptr) {
    std::fclose(csv_);
  }
}

void TimeseriesWriter::push(const StepRecord& step) {
  // Copy-assigning into a record of the same shape reuses its storage: no heap after the first
  // batch.
  if (filling_count_ < filling_.size()) {
    filling_[filling_count_] = step;
  } else {
    filling_.push_back(step);
  }
  ++filling_count_;
  if (filling_count_ == kBatchSteps) {
    std::unique_lock<std::mutex> lock(mutex_);
    handOver(lock);
  }
}

// Waits until the thread has written the previous batch, then gives it the filled one.
void TimeseriesWriter::handOver(std::unique_lock<std::mutex>& lock) {
  changed_.wait(lock, [this] { return !batch_waiting_; });
  filling_.swap(writing_);
  writing_count_ = filling_count_;
  filling_count_ = 0;
  batch_waiting_ = true;
  changed_.notify_all();
}

void TimeseriesWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return batch_waiting_ || ending_; });
    if (!batch_waiting_) {
      return;  // ending, and every batch handed over is written
    }
    lock.unlock();
    for (std::size_t k = 0; k < writing_count_; ++k) {
      writeRow(writing_[k]);
    }
    lock.lock();
    batch_waiting_ = false;
    changed_.notify_all();
  }
}

void TimeseriesWriter::stop() noexcept {
  if (!thread_.joinable()) {
    return;
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (filling_count_ > 0) {
      handOver(lock);
    }
    ending_ = true;
    changed_.notify_all();
  }
  thread_.join();
}

void TimeseriesWriter::finish() {
  stop();
  if (csv_ == nullptr) {
    return;
  }
  const bool ok = !failed_ && std::fflush(csv_) == 0;
  std::fclose(csv_);
  csv_ = nullptr;
  if (!ok) {
    throw std::runtime_error(path_ + ": write failed (disk full?)");
  }
}

void TimeseriesWriter::append(double value) {
  // Shortest representation that reads back to the same double: exact and compact.
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  line_.push_back(',');
  line_.append(buffer, result.ptr);
}

void TimeseriesWriter::writeRow(const StepRecord& step) {
  line_.clear();
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), step.time_s);
  line_.append(buffer, result.ptr);
  auto append3 = [this](const Vec3& v) {
    for (int c = 0; c < 3; ++c) {
      append(v(c));
    }
  };
  append3(step.object_desired.position);
  append3(step.object_actual.position);
  append3(step.external_force);
  for (std::size_t i = 0; i < step.agents.size(); ++i) {
    const AgentRecord& r = step.agents[i];
    const FrameTransform& base = scenario_.agents[i].base_frame;
    const Vec3 world[3] = {r.desired.position, r.reference.position, r.actual};
    for (const Vec3& p : world) {
      append3(base.pointToFrame(p));
    }
    for (const Vec3& p : world) {
      append3(p);
    }
    for (const JointValues* torque : {&r.torque_commanded, &r.torque_applied}) {
      for (Eigen::Index joint = 0; joint < torque->size(); ++joint) {
        append((*torque)(joint));
      }
    }
    append3(r.grasp_force);
    append3(r.internal_force);
    // 1 when the arm ran on a safe torque this step, the simulator's or the agent's own: a
    // timing event, told apart from what the control law did.
    const bool safe = r.simulator_safe_torque || r.status == AgentStepStatus::kStale;
    line_.append(safe ? ",1" : ",0");
  }
  line_.push_back('\n');
  if (std::fwrite(line_.data(), 1, line_.size(), csv_) != line_.size()) {
    failed_ = true;  // read by finish() after the join
  }
}

}  // namespace coop
