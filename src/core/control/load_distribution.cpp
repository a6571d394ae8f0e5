#include "coop/core/control/load_distribution.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

namespace coop {
namespace {

// Eigenvalues of G_s G_s^T below this fraction of the largest are taken as zero: the squares of
// singular values, so a relative singular value of 1e-6, far below any grasp a carrier set can
// use (about 1e-1 for the shipped ones) and far above rounding (1e-16).
constexpr double kRelativeEigenvalueTolerance = 1e-12;

// (A)^+ of a symmetric positive semi-definite 6 x 6 matrix, without heap (fixed sizes).
Mat6 symmetricPseudoInverse(const Mat6& a) noexcept {
  const Eigen::SelfAdjointEigenSolver<Mat6> eigen(a);
  const Vec6& values = eigen.eigenvalues();  // ascending
  const double threshold = kRelativeEigenvalueTolerance * values(5);
  Vec6 inverse_values = Vec6::Zero();
  for (int k = 0; k < 6; ++k) {
    if (values(k) > threshold) {
      inverse_values(k) = 1.0 / values(k);
    }
  }
  const Mat6& v = eigen.eigenvectors();
  return v * inverse_values.asDiagonal() * v.transpose();
}

}  // namespace

Wrench carrierShare(const Quat& object_orientation, const std::vector<GraspGeometry>& grasps,
                    const CarrierMask& carrying, GraspContact contact, const Wrench& object_wrench,
                    std::size_t agent) noexcept {
  if (carrying[agent] == 0) {
    return Wrench::Zero();
  }
  const Mat3 rotation = object_orientation.toRotationMatrix();
  // sum_k G_k G_k^T over the carriers, G_k = [I; S(d_k)] (point) or [I 0; S(d_k) I] (rigid).
  Mat6 ggt = Mat6::Zero();
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    if (carrying[k] == 0) {
      continue;
    }
    const Mat3 s = skew(rotation * grasps[k].offset_object_m);
    ggt.topLeftCorner<3, 3>() += Mat3::Identity();
    ggt.topRightCorner<3, 3>() += s.transpose();
    ggt.bottomLeftCorner<3, 3>() += s;
    ggt.bottomRightCorner<3, 3>() += s * s.transpose();
    if (contact == GraspContact::kRigid) {
      ggt.bottomRightCorner<3, 3>() += Mat3::Identity();
    }
  }
  const Vec6 y = symmetricPseudoInverse(ggt) * object_wrench;
  const Mat3 s = skew(rotation * grasps[agent].offset_object_m);
  Wrench share = Wrench::Zero();
  share.head<3>() = y.head<3>() + s.transpose() * y.tail<3>();
  if (contact == GraspContact::kRigid) {
    share.tail<3>() = y.tail<3>();
  }
  return share;
}

Eigen::MatrixXd carrierGraspMatrix(const Quat& object_orientation,
                                   const std::vector<GraspGeometry>& grasps,
                                   const CarrierMask& carrying, GraspContact contact) {
  const Mat3 rotation = object_orientation.toRotationMatrix();
  const Eigen::Index columns = contact == GraspContact::kPoint ? 3 : 6;
  const auto n = static_cast<Eigen::Index>(grasps.size());
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, columns * n);
  for (Eigen::Index k = 0; k < n; ++k) {
    if (carrying[static_cast<std::size_t>(k)] == 0) {
      continue;
    }
    const Vec3 offset = rotation * grasps[static_cast<std::size_t>(k)].offset_object_m;
    g.block<3, 3>(0, columns * k) = Mat3::Identity();
    g.block<3, 3>(3, columns * k) = skew(offset);
    if (contact == GraspContact::kRigid) {
      g.block<3, 3>(3, columns * k + 3) = Mat3::Identity();
    }
  }
  return g;
}

GraspConditioning graspConditioning(const Eigen::MatrixXd& grasp_matrix,
                                    double relative_tolerance) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(grasp_matrix, Eigen::ComputeFullU);
  const Eigen::VectorXd& values = svd.singularValues();  // descending
  GraspConditioning c;
  c.largest_singular_value = values(0);
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    if (values(k) > relative_tolerance * values(0)) {
      ++c.rank;
    }
  }
  c.smallest_singular_value = values.size() >= 6 ? values(5) : 0.0;
  c.weakest_direction = svd.matrixU().col(5);
  return c;
}

}  // namespace coop
