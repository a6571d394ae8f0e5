#include "coop/core/control/ntsm.hpp"

#include <sstream>
#include <stdexcept>

namespace coop {
namespace {

void requirePositive(double value, const char* name) {
  if (!std::isfinite(value) || value <= 0.0) {
    std::ostringstream m;
    m << name << ": " << value << " must be finite and positive";
    throw std::invalid_argument(m.str());
  }
}

}  // namespace

void validateNtsmGains(const NtsmGains& g) {
  const int p = g.alpha_numerator;
  const int q = g.alpha_denominator;
  const bool odd = p > 0 && q > 0 && p % 2 == 1 && q % 2 == 1;
  // Adjacent odd numbers with p/q in (1, 2): p = q + 2 and q >= 3.
  if (!odd || p != q + 2 || q < 3) {
    std::ostringstream m;
    m << "alpha: " << p << "/" << q
      << " is not a ratio p/q of adjacent odd numbers with 1 < p/q < 2 (e.g. 5/3, 7/5)";
    throw std::invalid_argument(m.str());
  }
  requirePositive(g.beta, "beta");
  requirePositive(g.kappa, "kappa");
  requirePositive(g.switching_sharpness, "k_s");
}

}  // namespace coop
