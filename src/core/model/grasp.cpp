#include "coop/core/model/grasp.hpp"

namespace coop {

Eigen::MatrixXd graspMatrix(const Quat& object_orientation,
                            const std::vector<GraspGeometry>& grasps) {
  const Mat3 rotation = object_orientation.toRotationMatrix();
  const auto n = static_cast<Eigen::Index>(grasps.size());
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(6, 6 * n);
  for (Eigen::Index k = 0; k < n; ++k) {
    g.block<3, 3>(0, 6 * k) = Mat3::Identity();
    g.block<3, 3>(3, 6 * k) = skew(rotation * grasps[static_cast<std::size_t>(k)].offset_object_m);
    g.block<3, 3>(3, 6 * k + 3) = Mat3::Identity();
  }
  return g;
}

Eigen::MatrixXd translationalGraspMatrix(int agent_count) {
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(3, 3 * agent_count);
  for (int k = 0; k < agent_count; ++k) {
    g.block<3, 3>(0, 3 * k) = Mat3::Identity();
  }
  return g;
}

}  // namespace coop
