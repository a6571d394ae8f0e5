#pragma once
// One agent's full control step (Fig. 1): admittance over the communication graph, load
// distribution (centralized from the leader, or decentralized by II.H), then the scenario's
// control law (control_law.hpp: NTSM or the impedance baseline) in the arm's base frame, mapped to
// joint torques by tau = J^T u (plus the null-space damping of a redundant arm). Inputs are latest
// values set before step(); step() allocates nothing and never throws. Written for any arm of Dof
// joints and a task of TaskDim coordinates; the library instantiates the paper's 3-DOF arm, and
// agent_controller.hxx instantiates another.

#include <cstddef>
#include <vector>

#include "coop/core/control/admittance.hpp"
#include "coop/core/control/agent_loss.hpp"
#include "coop/core/control/communication_graph.hpp"
#include "coop/core/control/control_law.hpp"
#include "coop/core/control/decentralized_estimates.hpp"
#include "coop/core/control/load_distribution.hpp"
#include "coop/core/math/frames.hpp"
#include "coop/core/model/grasp.hpp"
#include "coop/core/model/object.hpp"
#include "coop/core/model/task_space.hpp"

namespace coop {

struct AgentControllerConfig {
  std::size_t agent_index = 0;
  ControlLaw law = ControlLaw::kAdmittanceNtsm;
  AdmittanceGains admittance;
  NtsmGains ntsm;
  std::vector<GraspGeometry> grasps;  // every agent's grasp, in agent order
  FrameTransform base_frame;          // world -> this arm's base frame (II.F)
  ObjectParameters object;            // for the load-distribution feed-forward (Eq. 3)
};

enum class AgentStepStatus {
  kOk,
  kSingular,  // J is singular: the command is gravity compensation only
  kStale,     // no fresh input within the stale limit: the safe action (gravity compensation)
};

template <int Dof, int TaskDim = Dof>
struct AgentStepOutput {
  Eigen::Matrix<double, Dof, 1> joint_torque = Eigen::Matrix<double, Dof, 1>::Zero();  // [N m]
  TaskVector<TaskDim> task_input = TaskVector<TaskDim>::Zero();  // u_i, base frame
  AgentStepStatus status = AgentStepStatus::kOk;
};

template <int Dof, int TaskDim = Dof>
class AgentController {
 public:
  using Arm = ArmModel<Dof, TaskDim>;
  using JointVector = typename Arm::JointVector;
  using Vector = TaskVector<TaskDim>;
  using Output = AgentStepOutput<Dof, TaskDim>;
  using Dynamics = TaskSpaceDynamics<TaskDim, Dof>;

  /// Throws std::invalid_argument when the configuration does not fit the graph (agent index,
  /// grasp count, impedance without the leader's trajectory) or a gain is invalid.
  AgentController(const Arm& nominal_arm, const CommunicationGraph& graph,
                  AgentControllerConfig config);

  /// Starts the reference at the given state (world frame), typically the desired grasp state.
  void reset(const CartesianState& initial_reference_world) noexcept;

  void setDesiredObject(const CartesianState& object_world) noexcept {
    desired_object_ = object_world;
    has_desired_object_ = true;
  }
  /// Agent j's reference X_rj (world). Returns false, and ignores it, unless j is a neighbour.
  bool setNeighbourReference(std::size_t agent, const CartesianState& reference_world) noexcept;
  /// Agent j's measured grasp-point state X_j (world), for the II.H load estimate.
  bool setNeighbourMeasured(std::size_t agent, const CartesianState& measured_world) noexcept;
  /// h_ei in the world frame.
  void setExternalWrench(const Wrench& wrench_world) noexcept { external_wrench_ = wrench_world; }

  /// Agent j is lost (docs/faults_model.md): it no longer carries, so the load feed-forward
  /// splits h_o over the others; if j is a neighbour, its link follows the agent-loss rule and
  /// its samples are ignored from now on. Returns false, and changes nothing, for an unknown
  /// agent or this agent itself. Allocates nothing.
  bool markAgentLost(std::size_t agent, const AgentLossRule& rule) noexcept;
  /// Agent j, lost, is heard again (it rejoined, or its silence was a stall): it carries its
  /// share again and its link is back at its nominal weight. The load share moves to the new
  /// split over `ramp_s` (0: at once). Returns false, and changes nothing, for an agent that is
  /// not lost. Allocates nothing.
  bool markAgentBack(std::size_t agent, const AgentLossRule& rule, double ramp_s = 0.0) noexcept;
  /// True when the agent uses the leader's desired object: b_i > 0, or an orphan's fallback.
  bool listensToLeader() const noexcept { return leader_link_.weight > 0.0; }
  /// Which agents carry the object, as this agent knows it.
  const CarrierMask& carriers() const noexcept { return carrying_; }
  /// The load feed-forward h_ff of the last step (Eq. 8), world frame.
  const Vector& loadShareWorld() const noexcept { return load_share_world_; }

  const Output& step(const JointVector& q, const JointVector& qdot, double dt_s) noexcept;

  const CartesianState& referenceWorld() const noexcept { return reference_world_; }
  /// x_di: the desired grasp-point state from the leader (world), valid when hearing the leader.
  const CartesianState& desiredWorld() const noexcept { return desired_world_; }
  const AdmittanceController& admittance() const noexcept { return admittance_; }
  const Dynamics& dynamics() const noexcept { return dynamics_; }
  std::size_t agentIndex() const noexcept { return config_.agent_index; }

 private:
  struct NeighbourSlot {
    std::size_t agent = 0;
    bool has_reference = false;
    bool has_measured = false;
    CartesianState reference;  // X_rj, world
    CartesianState measured;   // X_j, world
  };

  Vector loadFeedforwardWorld() const noexcept;
  Vector objectShare(const CartesianState& object_world) const noexcept;
  Vector shareOver(const CarrierMask& carrying, bool all_carrying,
                   const CartesianState& object_world, const Wrench& required) const noexcept;
  NeighbourSlot* slotOf(std::size_t agent) noexcept;

  const Arm& arm_;
  AgentControllerConfig config_;
  double leader_weight_;
  InputLink leader_link_;
  AdmittanceController admittance_;
  bool shapes_reference_by_admittance_;  // the law's row: the reference is the admittance's
  ControlLawStep<TaskDim> law_step_;
  std::vector<NeighbourSlot> neighbours_;
  std::vector<InputLink> links_;  // parallel to neighbours_
  CarrierMask carrying_;          // agent index -> carries the object
  bool all_carrying_ = true;
  CarrierMask carrying_before_;     // the carriers before an agent came back, for the ramp
  double ramp_total_s_ = 0.0;       // markAgentBack's ramp
  double ramp_left_s_ = 0.0;        // > 0 while the share moves to the new split
  std::vector<int> slot_of_agent_;  // agent index -> slot, -1 if not heard
  std::vector<NeighbourReference> admittance_inputs_;  // scratch, sized once

  bool has_desired_object_ = false;
  CartesianState desired_object_;
  CartesianState desired_world_;
  CartesianState reference_world_;
  Wrench external_wrench_ = Wrench::Zero();
  Dynamics dynamics_;
  Vector load_share_world_ = Vector::Zero();
  Output output_;
};

extern template class AgentController<3>;

}  // namespace coop
