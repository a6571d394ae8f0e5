#pragma once
// The constraint-space mobility of N point contacts on one rigid object,
//   W = D + B Mo^-1 B^T,   D = blockdiag(A_i),   A_i = Jw_i M_i^-1 Jw_i^T,   B_i = [I, S(d_i)],
// with Mo = diag(m I, I_world) and d_i the grasp offset in world axes; W y = r gives the contact
// forces (and the projections' corrections) of the cooperative plant. It is solved by the
// Woodbury identity,
//   W^-1 = D^-1 - D^-1 B (Mo + B^T D^-1 B)^-1 B^T D^-1,
// so a solve costs a 3x3 factor per arm and one 6x6 for the object: linear in N where a factor
// of the whole 3N x 3N matrix is cubic. An arm near a singularity (A_i ill-conditioned) would
// make the identity inexact; then W is built in full and factored by LDLT instead.
// A released arm's row is y_i = r_i, decoupled from the others. Nothing allocates after the
// constructor.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "coop/core/math/types.hpp"

namespace coop {

class ContactMobility {
 public:
  explicit ContactMobility(std::size_t arms);

  /// Arm i's part: A_i, d_i, and whether its tip is bound to the object.
  void setArm(std::size_t i, const Mat3& arm_mobility, const Vec3& offset_world,
              bool attached) noexcept;
  /// Factors W for the arms set and the object's mass [kg] and world-axes inertia [kg m^2].
  void factor(double mass_kg, const Mat3& inertia_world_kg_m2) noexcept;
  /// y = W^-1 r, both 3N long. `r` and `y` may not alias.
  void solve(const Eigen::VectorXd& r, Eigen::VectorXd& y) const noexcept;
  /// True when the last factor() used the Woodbury identity (every held arm well-conditioned).
  bool factoredByArms() const noexcept { return by_arms_; }

 private:
  struct Arm {
    Mat3 mobility = Mat3::Identity();  // A_i
    Vec3 offset = Vec3::Zero();        // d_i
    bool attached = true;
    Mat3 inverse = Mat3::Identity();  // A_i^-1 (I for a released arm)
    Eigen::Matrix<double, 3, 6> inverse_times_b = Eigen::Matrix<double, 3, 6>::Zero();
  };

  void factorWhole(double mass_kg, const Mat3& inertia_world_kg_m2) noexcept;

  std::vector<Arm> arms_;
  bool by_arms_ = true;
  Eigen::LLT<Mat6> object_;  // Mo + B^T D^-1 B, positive definite as Mo is
  // The whole W and its factor, for an arm near a singularity.
  Eigen::MatrixXd whole_;
  Eigen::LDLT<Eigen::MatrixXd> whole_factor_;
};

}  // namespace coop
