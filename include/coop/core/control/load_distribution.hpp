#pragma once
// The load distribution of Eq. (4) over the agents that still carry the object: when an agent is
// lost, the survivors split h_o by the Moore-Penrose inverse of the grasp matrix built from their
// own grasps only (docs/faults_model.md). With every agent carrying, the controllers keep the
// closed forms of grasp.hpp, so a run without a fault computes what it always did.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "coop/core/math/quaternion.hpp"
#include "coop/core/math/types.hpp"
#include "coop/core/model/grasp.hpp"

namespace coop {

/// What one grasp passes to the object.
enum class GraspContact {
  kPoint,  // force only: the tips of the 3-DOF arms turn freely about the grasp (section IV)
  kRigid,  // force and moment: the 6-D grasp of Eq. (4)
};

/// carrying[k] != 0 while agent k holds the object and takes part in the distribution.
using CarrierMask = std::vector<std::uint8_t>;

/// Agent i's block of G_s^+ h_o, where G_s is the grasp matrix over the carriers (a lost agent's
/// columns are zero) and ^+ the Moore-Penrose inverse, formed as G_s^T (G_s G_s^T)^+ with the
/// 6 x 6 pseudo-inverse by eigen-decomposition: exact also when G_s loses rank. A point contact's
/// share has a zero moment part; a lost agent's share is zero. Allocates nothing.
Wrench carrierShare(const Quat& object_orientation, const std::vector<GraspGeometry>& grasps,
                    const CarrierMask& carrying, GraspContact contact, const Wrench& object_wrench,
                    std::size_t agent) noexcept;

/// G_s itself, 6 x 3N (point) or 6 x 6N (rigid), for analysis and tests (it allocates).
Eigen::MatrixXd carrierGraspMatrix(const Quat& object_orientation,
                                   const std::vector<GraspGeometry>& grasps,
                                   const CarrierMask& carrying, GraspContact contact);

/// How well a set of grasps holds a rigid body: the rank of G_s and its singular values. A rank
/// below 6 leaves a direction of the object's motion that no carrier resists.
struct GraspConditioning {
  int rank = 0;
  double largest_singular_value = 0.0;
  double smallest_singular_value = 0.0;   // the sixth, 0 when the rank is below 6
  Vec6 weakest_direction = Vec6::Zero();  // unit left singular vector of the smallest one
};

/// Singular values below `relative_tolerance` times the largest count as zero.
GraspConditioning graspConditioning(const Eigen::MatrixXd& grasp_matrix,
                                    double relative_tolerance = 1e-9);

}  // namespace coop
