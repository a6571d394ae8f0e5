#pragma once
// Sign-preserving fractional power sig^a(x) = sign(x) |x|^a, element-wise: the meaning of
// e^alpha in the NTSM surface (Eq. 7) and of edot^(2 - alpha) in Eq. (8) (docs/model.md section 1).

#include <Eigen/Core>
#include <cmath>

namespace coop {

inline double sigPower(double x, double exponent) noexcept {
  if (x == 0.0) {
    return 0.0;  // also avoids 0^a for a < 1 producing a non-finite derivative downstream
  }
  const double magnitude = std::pow(std::abs(x), exponent);
  return x > 0.0 ? magnitude : -magnitude;
}

template <typename Derived>
auto sigPower(const Eigen::MatrixBase<Derived>& x, double exponent) noexcept {
  return x.unaryExpr([exponent](double v) { return sigPower(v, exponent); });
}

}  // namespace coop
