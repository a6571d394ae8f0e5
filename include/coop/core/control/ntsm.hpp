#pragma once
// The non-singular terminal sliding mode controller of section III.B:
//   s = e + beta sig^alpha(edot)                                              (Eq. 7)
//   u = Cbar xdot + Gbar + Mbar (-sig^(2-alpha)(edot) / (alpha beta) + xddot_r
//       - kappa tanh(k_s s)) + h_ff                                           (Eq. 8)
// with h_ff the load-distribution feed-forward. No communication enters here.

#include <cmath>

#include "coop/core/control/task_error.hpp"
#include "coop/core/math/sig_power.hpp"
#include "coop/core/model/task_space.hpp"

namespace coop {

struct NtsmGains {
  int alpha_numerator = 0;           // p: alpha = p / q, adjacent odd numbers, 1 < alpha < 2
  int alpha_denominator = 0;         // q
  double beta = 0.0;                 // surface gain, > 0
  double kappa = 0.0;                // switching gain [m/s^2], > 0; bounds the rejected disturbance
  double switching_sharpness = 0.0;  // k_s in tanh(k_s s) [1/m], > 0

  double alpha() const noexcept {
    return static_cast<double>(alpha_numerator) / static_cast<double>(alpha_denominator);
  }
};

/// Throws std::invalid_argument naming the parameter unless p and q are positive adjacent odd
/// numbers with 1 < p/q < 2 and beta, kappa, k_s are finite and positive.
void validateNtsmGains(const NtsmGains& gains);

template <int TaskDim>
class NtsmController {
 public:
  using Vector = TaskVector<TaskDim>;

  explicit NtsmController(const NtsmGains& gains) : gains_(gains) {
    validateNtsmGains(gains_);
    alpha_ = gains_.alpha();
    rate_term_scale_ = 1.0 / (alpha_ * gains_.beta);
  }

  /// The task-space control input u_i (Eq. 8). All arguments in the arm's base frame; xdot is
  /// taken from the dynamics (J qdot), the pose from `actual`.
  Vector computeInput(const TaskSpaceTerms<TaskDim>& dynamics, const CartesianState& actual,
                      const CartesianState& reference, const Vector& feedforward) noexcept {
    const Vector e = taskPoseError<TaskDim>(actual, reference);
    const Vector edot = dynamics.task_velocity - taskVelocity<TaskDim>(reference);
    sliding_ = e + gains_.beta * sigPower(edot, alpha_);
    const Vector switching =
        (gains_.switching_sharpness * sliding_).array().tanh().matrix() * gains_.kappa;
    const Vector acceleration = -rate_term_scale_ * sigPower(edot, 2.0 - alpha_) +
                                taskAcceleration<TaskDim>(reference) - switching;
    return dynamics.coriolis_force + dynamics.gravity + dynamics.inertia * acceleration +
           feedforward;
  }

  /// s_i at the last call.
  const Vector& slidingVariable() const noexcept { return sliding_; }
  const NtsmGains& gains() const noexcept { return gains_; }

 private:
  NtsmGains gains_;
  double alpha_ = 0.0;
  double rate_term_scale_ = 0.0;
  Vector sliding_ = Vector::Zero();
};

}  // namespace coop
