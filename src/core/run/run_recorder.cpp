#include "coop/core/run/run_recorder.hpp"

#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "coop/core/run/run_folder.hpp"
#include "coop/core/run/timeseries_writer.hpp"

namespace coop {
namespace {

void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) {
    throw std::runtime_error(path + ": cannot be written");
  }
}

}  // namespace

double RunRecorder::Accumulator::rms() const noexcept {
  return count == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(count));
}

RunRecorder::RunRecorder(const Scenario& scenario, const std::string& out_dir)
    : scenario_(scenario), out_dir_(out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir_, ec);
  if (ec) {
    throw std::runtime_error(out_dir_ + ": cannot create the run folder: " + ec.message());
  }
  // A summary left by an earlier run would describe this one if it stops early.
  std::filesystem::remove(out_dir_ + "/summary.json", ec);
  const Scenario& s = scenario_;
  writeText(out_dir_ + "/scenario.yaml", effectiveScenarioYaml(s));
  csv_ = std::make_unique<TimeseriesWriter>(s, out_dir_ + "/timeseries.csv");
  agents_.resize(s.agentCount());

  // The admittance's static prediction per pulse: at rest Eq. (5) gives, over the graph,
  // K ((L + B) delta) = B h_e,i, one linear system per axis.
  const std::size_t n = s.agentCount();
  Eigen::MatrixXd laplacian =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    laplacian(ii, ii) += s.leader[i];
    for (std::size_t j = 0; j < n; ++j) {
      laplacian(ii, ii) += s.adjacency[i][j];
      laplacian(ii, static_cast<Eigen::Index>(j)) -= s.adjacency[i][j];
    }
  }
  std::vector<GraspGeometry> grasps;
  for (const ScenarioAgent& a : s.agents) {
    grasps.push_back(a.grasp);
  }
  for (const ForcePulse& p : s.pulses) {
    PulseWindow w;
    w.to_s = p.start_s + p.duration_s - p.ramp_s;
    w.from_s = w.to_s - s.settle_window_s;
    w.reference_deflection_sum.assign(n, Vec3::Zero());
    Wrench h = Wrench::Zero();
    h.head<3>() = p.force_n;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), 3);
    for (std::size_t i = 0; i < n; ++i) {
      const Wrench share = distributeWrench(s.trajectory.orientation, grasps, h, i);
      for (int c = 0; c < 3; ++c) {
        rhs(static_cast<Eigen::Index>(i), c) = s.leader[i] * share(c) / s.admittance.stiffness(c);
      }
    }
    const Eigen::MatrixXd delta = laplacian.partialPivLu().solve(rhs);
    for (std::size_t i = 0; i < n; ++i) {
      w.predicted_reference_deflection.push_back(
          delta.row(static_cast<Eigen::Index>(i)).transpose());
    }
    pulses_.push_back(w);
  }
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::record(const StepRecord& step) {
  csv_->push(step);
  ++steps_;
  last_time_s_ = step.time_s;
  const bool free = !step.force_active;
  const double t = step.time_s;
  double internal_sq = 0.0;
  for (std::size_t i = 0; i < step.agents.size(); ++i) {
    const AgentRecord& r = step.agents[i];
    AgentStats& a = agents_[i];
    const double vs_reference = (r.actual - r.reference.position).norm();
    const double vs_desired = (r.actual - r.desired.position).norm();
    a.vs_reference.add(vs_reference);
    a.vs_desired.add(vs_desired);
    if (free) {
      a.vs_reference_free.add(vs_reference);
      a.vs_desired_free.add(vs_desired);
    }
    a.saturated_steps += r.saturated_joints > 0 ? 1 : 0;
    a.singular_steps += r.status == AgentStepStatus::kSingular ? 1 : 0;
    a.stale_steps += r.status == AgentStepStatus::kStale ? 1 : 0;
    internal_sq += r.internal_force.squaredNorm();
  }
  internal_force_.add(std::sqrt(internal_sq));
  object_vs_desired_.add((step.object_actual.position - step.object_desired.position).norm());
  max_constraint_violation_m_ = std::max(max_constraint_violation_m_, step.constraint_violation_m);
  for (PulseWindow& w : pulses_) {
    if (t >= w.from_s && t < w.to_s) {
      for (std::size_t i = 0; i < step.agents.size(); ++i) {
        w.reference_deflection_sum[i] +=
            step.agents[i].reference.position - step.agents[i].desired.position;
      }
      w.object_deflection_sum += step.object_actual.position - step.object_desired.position;
      ++w.samples;
    }
  }
}

nlohmann::json RunRecorder::finish(double wall_time_s, const nlohmann::json& extra) {
  csv_->finish();
  const Scenario& s = scenario_;
  const double duration = static_cast<double>(steps_) * s.controlPeriod();
  nlohmann::json j;
  j["coop_version"] = COOP_VERSION;  // which build made the run
  j[runFolderVersionKey()] = runFolderVersion();
  j["scenario"] = s.name;
  j["scenario_file"] = s.path;
  j["scenario_digest"] = digestText(scenarioDigest(s));
  j["controller"] = s.controllerName();
  j["arm_kind"] = s.arm_kind;  // the kind's joints are the tau columns' (one per joint)
  j["joint_count"] = s.jointCount();
  j["duration_s"] = duration;
  j["steps"] = steps_;
  j["wall_time_s"] = wall_time_s;
  j["real_time_factor"] = wall_time_s > 0.0 ? duration / wall_time_s : 0.0;
  j["max_constraint_violation_m"] = max_constraint_violation_m_;
  auto vec = [](const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const AgentStats& a = agents_[i];
    nlohmann::json agent;
    agent["agent"] = i + 1;
    agent["rms_actual_vs_reference_m"] = a.vs_reference.rms();
    agent["max_actual_vs_reference_m"] = a.vs_reference.max;
    agent["rms_actual_vs_desired_m"] = a.vs_desired.rms();
    agent["max_actual_vs_desired_m"] = a.vs_desired.max;
    agent["rms_actual_vs_reference_free_m"] = a.vs_reference_free.rms();
    agent["max_actual_vs_reference_free_m"] = a.vs_reference_free.max;
    agent["rms_actual_vs_desired_free_m"] = a.vs_desired_free.rms();
    agent["max_actual_vs_desired_free_m"] = a.vs_desired_free.max;
    agent["saturation_fraction"] = static_cast<double>(a.saturated_steps) /
                                   static_cast<double>(std::max<std::size_t>(1, steps_));
    agent["singular_steps"] = a.singular_steps;
    agent["stale_steps"] = a.stale_steps;
    j["agents"].push_back(agent);
  }
  j["object"]["internal_force_rms_n"] = internal_force_.rms();
  j["object"]["internal_force_max_n"] = internal_force_.max;
  j["object"]["object_rms_vs_desired_m"] = object_vs_desired_.rms();
  j["object"]["object_max_vs_desired_m"] = object_vs_desired_.max;
  j["pulses"] = nlohmann::json::array();
  for (std::size_t k = 0; k < pulses_.size(); ++k) {
    const PulseWindow& w = pulses_[k];
    nlohmann::json p;
    p["force_n"] = vec(s.pulses[k].force_n);
    p["settle_window_s"] = nlohmann::json::array({w.from_s, w.to_s});
    const double samples = static_cast<double>(std::max<std::size_t>(1, w.samples));
    Vec3 predicted_object = Vec3::Zero();
    double worst_relative = 0.0;
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      const Vec3 measured = w.reference_deflection_sum[i] / samples;
      const Vec3& predicted = w.predicted_reference_deflection[i];
      const double relative =
          predicted.norm() > 0.0 ? (measured - predicted).norm() / predicted.norm() : 0.0;
      worst_relative = std::max(worst_relative, relative);
      predicted_object += predicted / static_cast<double>(agents_.size());
      nlohmann::json r;
      r["agent"] = i + 1;
      r["reference_deflection_m"] = vec(measured);
      r["predicted_deflection_m"] = vec(predicted);
      r["relative_error"] = relative;
      p["references"].push_back(r);
    }
    const Vec3 object = w.object_deflection_sum / samples;
    p["object_deflection_m"] = vec(object);
    p["object_predicted_deflection_m"] = vec(predicted_object);
    p["object_relative_error"] = predicted_object.norm() > 0.0
                                     ? (object - predicted_object).norm() / predicted_object.norm()
                                     : 0.0;
    p["worst_reference_relative_error"] = worst_relative;
    j["pulses"].push_back(p);
  }
  for (const auto& [key, value] : extra.items()) {
    j[key] = value;
  }
  writeText(out_dir_ + "/summary.json", j.dump(2) + "\n");
  return j;
}

}  // namespace coop
