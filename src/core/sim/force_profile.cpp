#include "coop/core/sim/force_profile.hpp"

#include <sstream>
#include <stdexcept>

namespace coop {

ForceProfile::ForceProfile(std::vector<ForcePulse> pulses) : pulses_(std::move(pulses)) {
  for (std::size_t k = 0; k < pulses_.size(); ++k) {
    const ForcePulse& p = pulses_[k];
    auto fail = [k](const char* field, double value, const char* what) {
      std::ostringstream m;
      m << "pulses[" << k << "]." << field << ": " << value << " " << what;
      throw std::invalid_argument(m.str());
    };
    if (!std::isfinite(p.start_s) || p.start_s < 0.0) {
      fail("start_s", p.start_s, "must be finite and non-negative");
    }
    if (!std::isfinite(p.duration_s) || p.duration_s <= 0.0) {
      fail("duration_s", p.duration_s, "must be finite and positive");
    }
    if (!std::isfinite(p.ramp_s) || p.ramp_s < 0.0 || p.ramp_s > p.duration_s / 2) {
      fail("ramp_s", p.ramp_s, "must be between 0 and half the duration");
    }
    if (!p.force_n.allFinite()) {
      fail("force_n", p.force_n.norm(), "must be finite");
    }
  }
}

}  // namespace coop
