#pragma once
// The external force on the object (the paper's Fig. 3): smooth pulses, each a raised-cosine
// ramp up, a plateau and a raised-cosine ramp down, added together.

#include <cmath>
#include <vector>

#include "coop/core/math/types.hpp"

namespace coop {

struct ForcePulse {
  double start_s = 0.0;
  double duration_s = 0.0;      // from the start of the ramp up to the end of the ramp down
  double ramp_s = 0.0;          // length of each ramp, <= duration / 2
  Vec3 force_n = Vec3::Zero();  // plateau force, world frame
};

class ForceProfile {
 public:
  ForceProfile() = default;
  /// Throws std::invalid_argument naming the pulse and field on non-finite values, negative
  /// times or a ramp longer than half the pulse.
  explicit ForceProfile(std::vector<ForcePulse> pulses);

  Vec3 force(double t_s) const noexcept {
    Vec3 f = Vec3::Zero();
    for (const ForcePulse& p : pulses_) {
      f += p.force_n * envelope(p, t_s);
    }
    return f;
  }
  /// True while any pulse acts (its envelope is non-zero).
  bool active(double t_s) const noexcept {
    for (const ForcePulse& p : pulses_) {
      if (t_s > p.start_s && t_s < p.start_s + p.duration_s) {
        return true;
      }
    }
    return false;
  }
  const std::vector<ForcePulse>& pulses() const noexcept { return pulses_; }

  static double envelope(const ForcePulse& p, double t) noexcept {
    const double tau = t - p.start_s;
    if (tau <= 0.0 || tau >= p.duration_s) {
      return 0.0;
    }
    const double edge = std::min(tau, p.duration_s - tau);
    if (p.ramp_s <= 0.0 || edge >= p.ramp_s) {
      return 1.0;
    }
    return 0.5 - 0.5 * std::cos(M_PI * edge / p.ramp_s);
  }

 private:
  std::vector<ForcePulse> pulses_;
};

}  // namespace coop
