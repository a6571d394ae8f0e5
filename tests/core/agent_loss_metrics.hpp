#pragma once
// What an agent loss does to the carried object, measured against the same scenario without the
// fault (docs/faults_model.md, "Measured"): the two runs are stepped side by side.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "coop/core/run/closed_loop.hpp"

namespace coop::test {

struct LossMetrics {
  double drop_m = 0.0;                  // largest z_no_fault - z_fault after the loss
  double peak_error_m = 0.0;            // largest |p_o - p_od| after the loss
  double baseline_peak_error_m = 0.0;   // the same over the same window without the fault
  double peak_deviation_m = 0.0;        // largest |p_fault - p_no_fault| after the loss
  double peak_tilt_deg = 0.0;           // largest rotation of the object from its desired pose
  double baseline_peak_tilt_deg = 0.0;  // the same without the fault
  double peak_turn_deg = 0.0;           // largest rotation from the pose of the no-fault run
  double final_error_m = 0.0;           // |p_o - p_od| at the last step
  // From the loss until the survivors carry the full load: their commanded feed-forward, and
  // the forces their tips apply in the plant, are within 5 % of the weight (vertically) and stay
  // there for the 0.5 s window that follows. Negative: never within the run.
  double commanded_full_load_s = -1.0;
  double carried_full_load_s = -1.0;
  double carried_fraction_end = 0.0;  // survivors' vertical tip forces / weight, last step
  double peak_internal_force_n = 0.0;
  double baseline_peak_internal_force_n = 0.0;
  bool finite = true;
};

// Tracks the first time from which a condition holds for `window_s` without a break.
class SteadyWithin {
 public:
  explicit SteadyWithin(double window_s) : window_s_(window_s) {}
  void add(double t_s, bool inside) {
    if (!inside) {
      candidate_s_ = -1.0;
      return;
    }
    if (candidate_s_ < 0.0) {
      candidate_s_ = t_s;
    }
    if (found_s_ < 0.0 && t_s - candidate_s_ >= window_s_) {
      found_s_ = candidate_s_;
    }
  }
  double found() const { return found_s_; }

 private:
  double window_s_;
  double candidate_s_ = -1.0;
  double found_s_ = -1.0;
};

inline double maxInternalForce(const ClosedLoop& loop) {
  double worst = 0.0;
  for (std::size_t i = 0; i < loop.agentCount(); ++i) {
    worst = std::max(worst, loop.agent(i).internal_force.norm());
  }
  return worst;
}

inline LossMetrics measureLoss(const Scenario& scenario, const RunFaults& faults) {
  ClosedLoop baseline(scenario, RunFaults{});
  ClosedLoop faulted(scenario, faults);
  const double t_loss = faults.lost_agents.front().time_s;
  const double weight_n = scenario.object.mass_kg * -scenario.object.gravity_m_s2.z();
  SteadyWithin commanded(0.5), carried(0.5);
  LossMetrics m;
  while (!faulted.done()) {
    baseline.step();
    faulted.step();
    const StepRecord& r = faulted.record();
    if (r.time_s < t_loss) {
      continue;
    }
    const Vec3 p = r.object_actual.position;
    m.finite = m.finite && p.allFinite();
    m.drop_m = std::max(m.drop_m, baseline.objectActual().position.z() - p.z());
    m.peak_error_m = std::max(m.peak_error_m, (p - r.object_desired.position).norm());
    m.baseline_peak_error_m = std::max(
        m.baseline_peak_error_m,
        (baseline.objectActual().position - baseline.record().object_desired.position).norm());
    const Quat& q = r.object_actual.orientation;
    const Quat& q_baseline = baseline.objectActual().orientation;
    const double degrees = 180.0 / M_PI;
    m.peak_deviation_m =
        std::max(m.peak_deviation_m, (p - baseline.objectActual().position).norm());
    m.peak_tilt_deg =
        std::max(m.peak_tilt_deg, degrees * q.angularDistance(r.object_desired.orientation));
    m.baseline_peak_tilt_deg = std::max(
        m.baseline_peak_tilt_deg,
        degrees * q_baseline.angularDistance(baseline.record().object_desired.orientation));
    m.peak_turn_deg = std::max(m.peak_turn_deg, degrees * q.angularDistance(q_baseline));
    m.final_error_m = (p - r.object_desired.position).norm();
    double commanded_z = 0.0, carried_z = 0.0;
    for (std::size_t i = 0; i < faulted.agentCount(); ++i) {
      if (!faulted.agentLost(i)) {
        commanded_z += faulted.agentSide(i).controller().loadShareWorld().z();
        carried_z += r.agents[i].grasp_force.z();
      }
    }
    commanded.add(r.time_s - t_loss, std::abs(commanded_z - weight_n) <= 0.05 * weight_n);
    carried.add(r.time_s - t_loss, std::abs(carried_z - weight_n) <= 0.05 * weight_n);
    m.carried_fraction_end = carried_z / weight_n;
    m.peak_internal_force_n = std::max(m.peak_internal_force_n, maxInternalForce(faulted));
    m.baseline_peak_internal_force_n =
        std::max(m.baseline_peak_internal_force_n, maxInternalForce(baseline));
  }
  m.commanded_full_load_s = commanded.found();
  m.carried_full_load_s = carried.found();
  return m;
}

inline std::string describe(const LossMetrics& m) {
  char text[768];
  std::snprintf(text, sizeof(text),
                "drop %.3f mm, peak deviation from the no-fault run %.3f mm and %.3f deg, peak "
                "error %.3f mm (no fault %.3f mm), peak tilt %.3f deg (no fault %.3f deg), "
                "final error %.3f mm, full load commanded after %.4f s, carried after %.4f s "
                "(end: %.3f of the weight), internal force peak %.3f N (no fault %.3f N)",
                1e3 * m.drop_m, 1e3 * m.peak_deviation_m, m.peak_turn_deg, 1e3 * m.peak_error_m,
                1e3 * m.baseline_peak_error_m, m.peak_tilt_deg, m.baseline_peak_tilt_deg,
                1e3 * m.final_error_m, m.commanded_full_load_s, m.carried_full_load_s,
                m.carried_fraction_end, m.peak_internal_force_n, m.baseline_peak_internal_force_n);
  return text;
}

inline RunFaults agentLost(std::size_t agent, double time_s, AgentFault::Variant variant,
                           double detection_delay_s) {
  RunFaults f;
  f.lost_agents.push_back({agent, time_s, variant, detection_delay_s});
  return f;
}

}  // namespace coop::test
