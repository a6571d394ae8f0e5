#include "coop/core/control/admittance.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace coop {
namespace {

void requirePositive(const Vec6& v, const char* name) {
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(v(k)) || v(k) <= 0.0) {
      std::ostringstream m;
      m << name << "[" << k << "]: " << v(k) << " must be finite and positive";
      throw std::invalid_argument(m.str());
    }
  }
}

// [p_r - p; E(xi_r, xi)] and xdot_r - xdot, xddot of `other`, weighted and accumulated.
void accumulate(double weight, const CartesianState& reference, const CartesianState& other,
                Vec6& error, Vec6& error_rate, Vec6& acceleration_sum) noexcept {
  error.head<3>() += weight * (reference.position - other.position);
  error.tail<3>() += weight * orientationError(reference.orientation, other.orientation);
  error_rate += weight * (reference.twist() - other.twist());
  acceleration_sum += weight * other.acceleration();
}

}  // namespace

void validateAdmittanceGains(const AdmittanceGains& gains) {
  requirePositive(gains.inertia, "inertia");
  requirePositive(gains.damping, "damping");
  requirePositive(gains.stiffness, "stiffness");
}

AdmittanceController::AdmittanceController(const AdmittanceGains& gains) : gains_(gains) {
  validateAdmittanceGains(gains_);
  inverse_inertia_ = gains_.inertia.cwiseInverse();
}

void AdmittanceController::reset(const CartesianState& initial_reference) noexcept {
  state_ = initial_reference;
  output_ = initial_reference;
  error_.setZero();
}

const CartesianState& AdmittanceController::step(const AdmittanceInputs& in, double dt) noexcept {
  Vec6 error = Vec6::Zero();
  Vec6 error_rate = Vec6::Zero();
  Vec6 acceleration_sum = Vec6::Zero();
  double normaliser = 0.0;
  if (in.leader_weight > 0.0) {
    accumulate(in.leader_weight, state_, in.desired, error, error_rate, acceleration_sum);
    normaliser += in.leader_weight;
  }
  for (std::size_t k = 0; k < in.neighbour_count; ++k) {
    const NeighbourReference& n = in.neighbours[k];
    accumulate(n.weight, state_, n.estimate, error, error_rate, acceleration_sum);
    normaliser += n.weight;
  }
  error_ = error;

  Vec6 acceleration = Vec6::Zero();
  if (normaliser > 0.0) {
    // Eq. (6); only agents that hear the leader feel the external wrench (the b_i h_ei term),
    // the others feel it through their neighbours' references.
    const Vec6 target = in.leader_weight * in.external_wrench -
                        gains_.damping.cwiseProduct(error_rate) -
                        gains_.stiffness.cwiseProduct(error);
    acceleration = (inverse_inertia_.cwiseProduct(target) + acceleration_sum) / normaliser;
  } else {
    state_.linear_velocity.setZero();
    state_.angular_velocity.setZero();
  }
  state_.linear_acceleration = acceleration.head<3>();
  state_.angular_acceleration = acceleration.tail<3>();
  output_ = state_;

  // Semi-implicit Euler to t + dt: the velocity just updated drives the pose.
  state_.linear_velocity += dt * acceleration.head<3>();
  state_.angular_velocity += dt * acceleration.tail<3>();
  state_.position += dt * state_.linear_velocity;
  state_.orientation = integrateOrientation(state_.orientation, state_.angular_velocity, dt);
  return output_;
}

}  // namespace coop
