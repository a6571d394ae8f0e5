#pragma once
// The run folder of one closed-loop run: timeseries.csv (every control step), scenario.yaml
// (the effective configuration) and summary.json (the numbers a person checks).

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/run/closed_loop.hpp"

namespace coop {

class TimeseriesWriter;

class RunRecorder {
 public:
  /// Creates the folder (and parents) and writes scenario.yaml and the CSV header. Throws
  /// std::runtime_error naming the path when it cannot.
  RunRecorder(const Scenario& scenario, const std::string& out_dir);
  ~RunRecorder();
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  /// Appends one step to the CSV and the statistics.
  void record(const StepRecord& step);
  /// Closes the CSV, writes summary.json (with the keys of `extra` added) and returns it.
  nlohmann::json finish(double wall_time_s, const nlohmann::json& extra = nlohmann::json::object());

 private:
  struct Accumulator {
    double sum_sq = 0.0;
    double max = 0.0;
    std::size_t count = 0;
    void add(double v) noexcept {
      sum_sq += v * v;
      max = v > max ? v : max;
      ++count;
    }
    double rms() const noexcept;
  };
  struct AgentStats {
    Accumulator vs_reference, vs_desired, vs_reference_free, vs_desired_free;
    std::size_t saturated_steps = 0;
    std::size_t singular_steps = 0;
    std::size_t stale_steps = 0;  // the agent sent its safe action: no fresh input
  };
  struct PulseWindow {
    double from_s = 0.0;
    double to_s = 0.0;
    std::vector<Vec3> reference_deflection_sum;  // per agent, sum of x_r - x_d
    Vec3 object_deflection_sum = Vec3::Zero();
    std::size_t samples = 0;
    std::vector<Vec3> predicted_reference_deflection;  // per agent, (L + B) delta = B h_e / K
  };

  const Scenario& scenario_;
  std::size_t steps_ = 0;
  double last_time_s_ = 0.0;
  std::string out_dir_;
  std::unique_ptr<TimeseriesWriter> csv_;
  std::vector<AgentStats> agents_;
  Accumulator internal_force_;
  Accumulator object_vs_desired_;
  double max_constraint_violation_m_ = 0.0;
  std::vector<PulseWindow> pulses_;
};

}  // namespace coop
