#include "coop/core/sim/contact_mobility.hpp"

#include <Eigen/LU>

#include "coop/core/math/quaternion.hpp"

namespace coop {
namespace {

// Below this (about 1 / cond(A_i)) the identity would lose more than about 1e-10 of relative
// accuracy to the whole factor; away from its singularities the Omni stays far above.
constexpr double kMinArmConditionReciprocal = 1e-6;

}  // namespace

ContactMobility::ContactMobility(std::size_t arms)
    : arms_(arms),
      whole_(Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(3 * arms),
                                   static_cast<Eigen::Index>(3 * arms))),
      whole_factor_(static_cast<Eigen::Index>(3 * arms)) {}

void ContactMobility::setArm(std::size_t i, const Mat3& arm_mobility, const Vec3& offset_world,
                             bool attached) noexcept {
  Arm& a = arms_[i];
  a.mobility = arm_mobility;
  a.offset = offset_world;
  a.attached = attached;
}

void ContactMobility::factor(double mass_kg, const Mat3& inertia_world_kg_m2) noexcept {
  Mat6 object = Mat6::Zero();
  object.topLeftCorner<3, 3>() = mass_kg * Mat3::Identity();
  object.bottomRightCorner<3, 3>() = inertia_world_kg_m2;
  by_arms_ = true;
  for (Arm& a : arms_) {
    if (!a.attached) {
      a.inverse.setIdentity();
      a.inverse_times_b.setZero();
      continue;
    }
    // A_i is symmetric positive definite: det / (trace / 3)^3 is at most 1 and about
    // 3.4 lambda_min / lambda_max when one eigenvalue is small, a cheap guard on its condition.
    const double det = a.mobility.determinant();
    const double mean = a.mobility.trace() / 3.0;
    if (!(det > 0.0) || !(det >= kMinArmConditionReciprocal * mean * mean * mean)) {
      by_arms_ = false;
      break;
    }
    a.inverse = a.mobility.inverse();
    // D_i^-1 B_i = [A_i^-1, A_i^-1 S_i] and B_i^T D_i^-1 B_i by blocks, from A_i^-1 S_i.
    const Mat3 s_i = skew(a.offset);
    const Mat3 inverse_skew = a.inverse * s_i;
    a.inverse_times_b << a.inverse, inverse_skew;
    object.topLeftCorner<3, 3>() += a.inverse;
    object.topRightCorner<3, 3>() += inverse_skew;
    object.bottomLeftCorner<3, 3>() += inverse_skew.transpose();
    object.bottomRightCorner<3, 3>() += s_i.transpose() * inverse_skew;
  }
  if (by_arms_) {
    object_.compute(object);
    by_arms_ = object_.info() == Eigen::Success;
  }
  if (!by_arms_) {
    factorWhole(mass_kg, inertia_world_kg_m2);
  }
}

void ContactMobility::factorWhole(double mass_kg, const Mat3& inertia_world_kg_m2) noexcept {
  const Mat3 inverse_inertia = inertia_world_kg_m2.inverse();
  const std::size_t n = arms_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Mat3 si = skew(arms_[i].offset);
    for (std::size_t k = 0; k < n; ++k) {
      Mat3 block =
          Mat3::Identity() / mass_kg + si * inverse_inertia * skew(arms_[k].offset).transpose();
      if (i == k) {
        block += arms_[i].mobility;
      }
      if (!arms_[i].attached || !arms_[k].attached) {
        block = i == k ? Mat3(Mat3::Identity()) : Mat3(Mat3::Zero());
      }
      whole_.block<3, 3>(static_cast<Eigen::Index>(3 * i), static_cast<Eigen::Index>(3 * k)) =
          block;
    }
  }
  whole_factor_.compute(whole_);
}

void ContactMobility::solve(const Eigen::VectorXd& r, Eigen::VectorXd& y) const noexcept {
  if (!by_arms_) {
    y = whole_factor_.solve(r);
    return;
  }
  // t = B^T D^-1 r, u = (Mo + B^T D^-1 B)^-1 t, y = D^-1 r - D^-1 B u.
  Vec6 t = Vec6::Zero();
  for (std::size_t i = 0; i < arms_.size(); ++i) {
    t += arms_[i].inverse_times_b.transpose() * r.segment<3>(static_cast<Eigen::Index>(3 * i));
  }
  const Vec6 u = object_.solve(t);
  for (std::size_t i = 0; i < arms_.size(); ++i) {
    const Arm& a = arms_[i];
    const auto at = static_cast<Eigen::Index>(3 * i);
    y.segment<3>(at) = a.inverse * r.segment<3>(at) - a.inverse_times_b * u;
  }
}

}  // namespace coop
