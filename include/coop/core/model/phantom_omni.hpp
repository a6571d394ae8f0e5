#pragma once
// The Phantom Omni 3-DOF arm (paper section IV.A, docs/model.md section 3): kinematics in the
// device's frame (origin at the tip in the home pose), the closed-form dynamics structure of
// Cavusoglu, Feygin and Tendick with C derived by Christoffel symbols.

#include "coop/core/model/arm_model.hpp"

namespace coop {

/// Every constant of docs/model.md section 3. Loaded from a parameter file (scenarios/arms/), never
/// written in code.
struct PhantomOmniParameters {
  double l1_m = 0.0;  // upper arm
  double l2_m = 0.0;  // forearm
  double l3_m = 0.0;
  double l5_m = 0.0;
  double l6_m = 0.0;
  double mass_a_kg = 0.0;
  double mass_c_kg = 0.0;
  double mass_be_kg = 0.0;
  double mass_df_kg = 0.0;
  double inertia_a_xx = 0.0, inertia_a_yy = 0.0, inertia_a_zz = 0.0;  // [kg m^2]
  double inertia_c_xx = 0.0, inertia_c_yy = 0.0, inertia_c_zz = 0.0;
  double inertia_be_xx = 0.0, inertia_be_yy = 0.0, inertia_be_zz = 0.0;
  double inertia_df_xx = 0.0, inertia_df_yy = 0.0, inertia_df_zz = 0.0;
  double inertia_base_yy = 0.0;
  double gravity_m_s2 = 0.0;
  /// |det J| [m^3] below which the arm counts as singular (det J = l1 l2 R cos(q2 - q3)).
  double min_jacobian_determinant_m3 = 0.0;
};

class PhantomOmni final : public ArmModel<3, 3> {
 public:
  /// dynamics_scale multiplies M, C and G: 1 for the controllers' nominal model, 0.8 for the
  /// paper's uncertain plant (section IV.A).
  explicit PhantomOmni(const PhantomOmniParameters& parameters, double dynamics_scale = 1.0);

  void dynamics(const JointVector& q_rad, const JointVector& qdot_rad_s,
                Dynamics& out) const noexcept override;
  Vec3 tipPosition(const JointVector& q_rad) const noexcept override;
  TaskJacobian jacobian(const JointVector& q_rad) const noexcept override;
  TaskJacobian jacobianDot(const JointVector& q_rad,
                           const JointVector& qdot_rad_s) const noexcept override;
  JointMatrix inertia(const JointVector& q_rad) const noexcept override;
  JointMatrix coriolis(const JointVector& q_rad,
                       const JointVector& qdot_rad_s) const noexcept override;
  JointVector gravity(const JointVector& q_rad) const noexcept override;
  double potentialEnergy(const JointVector& q_rad) const noexcept override;
  bool inverseKinematics(const Vec3& position_m, JointVector& q_rad) const noexcept override;
  double minJacobianDeterminant() const noexcept override {
    return parameters_.min_jacobian_determinant_m3;
  }

  /// dM/dq_k, the three partial derivatives the Christoffel symbols are built from.
  void inertiaPartials(const JointVector& q_rad, JointMatrix partials[3]) const noexcept;

  const PhantomOmniParameters& parameters() const noexcept { return parameters_; }

 private:
  /// The sines and cosines every term is built from, evaluated once per state.
  struct Trig {
    double s1, c1, s2, c2, s3, c3;
    double cos_2q2, sin_2q2, cos_2q3, sin_2q3;  // double angles, by identity
    double sin_q2_q3, cos_q2_q3;                // of q2 - q3, by identity
  };
  static Trig trig(const JointVector& q_rad) noexcept;
  Vec3 tipAt(const Trig& t) const noexcept;
  TaskJacobian jacobianAt(const Trig& t) const noexcept;
  TaskJacobian jacobianDotAt(const Trig& t, const JointVector& qdot_rad_s) const noexcept;
  JointMatrix inertiaAt(const Trig& t) const noexcept;
  void inertiaPartialsAt(const Trig& t, JointMatrix partials[3]) const noexcept;
  JointVector gravityAt(const Trig& t) const noexcept;

  PhantomOmniParameters parameters_;
  // Closed-form coefficients of M and G (docs/model.md section 3), already multiplied by the
  // dynamics scale.
  double b1_, b2_, b3_, b4_, m22_, m33_;
  double gravity_q2_, gravity_q3_;  // G2 = gravity_q2_ cos q2, G3 = gravity_q3_ sin q3
};

}  // namespace coop
