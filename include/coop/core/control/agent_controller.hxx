#pragma once
// The definitions of AgentController, for the library's instantiation (agent_controller.cpp) and
// for an arm kind that instantiates its own: include this, then
//   template class coop::AgentController<Dof, TaskDim>;

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "coop/core/control/agent_controller.hpp"

namespace coop {

template <int Dof, int TaskDim>
AgentController<Dof, TaskDim>::AgentController(const Arm& nominal_arm,
                                               const CommunicationGraph& graph,
                                               AgentControllerConfig config)
    : arm_(nominal_arm),
      config_(std::move(config)),
      leader_weight_(0.0),
      admittance_(config_.admittance),
      shapes_reference_by_admittance_(controlLawRow(config_.law).shapes_reference_by_admittance),
      law_step_(config_.law, {config_.admittance, config_.ntsm}) {
  const std::size_t n = graph.agentCount();
  const std::size_t i = config_.agent_index;
  if (i >= n) {
    std::ostringstream m;
    m << "agent index " << i << " is outside the graph of " << n << " agents";
    throw std::invalid_argument(m.str());
  }
  if (config_.grasps.size() != n) {
    std::ostringstream m;
    m << "grasps: " << config_.grasps.size() << " given for " << n << " agents";
    throw std::invalid_argument(m.str());
  }
  leader_weight_ = graph.leader(i);
  leader_link_ = nominalLink(leader_weight_);
  const std::string law_problem =
      controlLawGraphProblem(config_.law, leader_weight_, !graph.neighbours(i).empty());
  if (!law_problem.empty()) {
    throw std::invalid_argument("agent " + std::to_string(i) + ": " + law_problem);
  }
  slot_of_agent_.assign(n, -1);
  for (std::size_t j : graph.neighbours(i)) {
    slot_of_agent_[j] = static_cast<int>(neighbours_.size());
    NeighbourSlot slot;
    slot.agent = j;
    neighbours_.push_back(slot);
    links_.push_back(nominalLink(graph.adjacency(i, j)));
  }
  admittance_inputs_.resize(neighbours_.size());
  carrying_.assign(n, 1);
  carrying_before_.assign(n, 1);
}

template <int Dof, int TaskDim>
void AgentController<Dof, TaskDim>::reset(const CartesianState& initial_reference_world) noexcept {
  admittance_.reset(initial_reference_world);
  reference_world_ = initial_reference_world;
  desired_world_ = initial_reference_world;
  for (NeighbourSlot& s : neighbours_) {
    s.has_reference = false;
    s.has_measured = false;
  }
  has_desired_object_ = false;
  external_wrench_.setZero();
}

template <int Dof, int TaskDim>
typename AgentController<Dof, TaskDim>::NeighbourSlot* AgentController<Dof, TaskDim>::slotOf(
    std::size_t agent) noexcept {
  if (agent >= slot_of_agent_.size() || slot_of_agent_[agent] < 0) {
    return nullptr;
  }
  return &neighbours_[static_cast<std::size_t>(slot_of_agent_[agent])];
}

template <int Dof, int TaskDim>
bool AgentController<Dof, TaskDim>::setNeighbourReference(
    std::size_t agent, const CartesianState& reference_world) noexcept {
  NeighbourSlot* slot = slotOf(agent);
  if (slot == nullptr || links_[static_cast<std::size_t>(slot - neighbours_.data())].lost) {
    return false;
  }
  slot->reference = reference_world;
  slot->has_reference = true;
  return true;
}

template <int Dof, int TaskDim>
bool AgentController<Dof, TaskDim>::setNeighbourMeasured(
    std::size_t agent, const CartesianState& measured_world) noexcept {
  NeighbourSlot* slot = slotOf(agent);
  if (slot == nullptr || links_[static_cast<std::size_t>(slot - neighbours_.data())].lost) {
    return false;
  }
  slot->measured = measured_world;
  slot->has_measured = true;
  return true;
}

namespace detail {

// The last estimate a lost neighbour left, held still: the pose it gave, at rest.
inline void holdStill(CartesianState& s) noexcept {
  s.linear_velocity.setZero();
  s.angular_velocity.setZero();
  s.linear_acceleration.setZero();
  s.angular_acceleration.setZero();
}

}  // namespace detail

template <int Dof, int TaskDim>
bool AgentController<Dof, TaskDim>::markAgentLost(std::size_t agent,
                                                  const AgentLossRule& rule) noexcept {
  if (agent >= carrying_.size() || agent == config_.agent_index) {
    return false;
  }
  carrying_[agent] = 0;
  all_carrying_ = false;
  if (NeighbourSlot* slot = slotOf(agent)) {
    links_[static_cast<std::size_t>(slot - neighbours_.data())].lost = true;
    detail::holdStill(slot->reference);
    detail::holdStill(slot->measured);
  }
  applyAgentLossRule(rule, leader_link_, links_);
  return true;
}

template <int Dof, int TaskDim>
bool AgentController<Dof, TaskDim>::markAgentBack(std::size_t agent, const AgentLossRule& rule,
                                                  double ramp_s) noexcept {
  if (agent >= carrying_.size() || carrying_[agent] != 0) {
    return false;
  }
  std::copy(carrying_.begin(), carrying_.end(), carrying_before_.begin());  // same size: no heap
  ramp_total_s_ = ramp_s;
  ramp_left_s_ = ramp_s;
  carrying_[agent] = 1;
  all_carrying_ = std::all_of(carrying_.begin(), carrying_.end(), [](auto c) { return c != 0; });
  if (NeighbourSlot* slot = slotOf(agent)) {
    links_[static_cast<std::size_t>(slot - neighbours_.data())].lost = false;
  }
  applyAgentLossRule(rule, leader_link_, links_);
  return true;
}

// While an agent that came back takes its share again, the share moves linearly from the one
// without it to the one with it (its own torque ramps the same way), so that no arm's
// feed-forward steps.
template <int Dof, int TaskDim>
typename AgentController<Dof, TaskDim>::Vector AgentController<Dof, TaskDim>::objectShare(
    const CartesianState& object_world) const noexcept {
  const Wrench required = requiredObjectWrench(config_.object, object_world);
  const Vector now = shareOver(carrying_, all_carrying_, object_world, required);
  if (ramp_left_s_ <= 0.0) {
    return now;
  }
  const double r = 1.0 - ramp_left_s_ / ramp_total_s_;
  return (1.0 - r) * shareOver(carrying_before_, false, object_world, required) + r * now;
}

template <int Dof, int TaskDim>
typename AgentController<Dof, TaskDim>::Vector AgentController<Dof, TaskDim>::shareOver(
    const CarrierMask& carrying, bool all_carrying, const CartesianState& object_world,
    const Wrench& required) const noexcept {
  if (!all_carrying) {
    // The survivors' grasp matrix and its pseudo-inverse (docs/faults_model.md).
    const GraspContact contact = TaskDim == 3 ? GraspContact::kPoint : GraspContact::kRigid;
    return carrierShare(object_world.orientation, config_.grasps, carrying, contact, required,
                        config_.agent_index)
        .template head<TaskDim>();
  }
  if constexpr (TaskDim == 3) {
    // Point contacts pass force only: the translational grasp matrix [I3 ... I3] of II.E.
    return distributeForce(config_.grasps.size(), required.head<3>());
  } else {
    return distributeWrench(object_world.orientation, config_.grasps, required,
                            config_.agent_index);
  }
}

template <int Dof, int TaskDim>
typename AgentController<Dof, TaskDim>::Vector AgentController<Dof, TaskDim>::loadFeedforwardWorld()
    const noexcept {
  // Nbar_i^-1 (sum_j a_ij h~_di^j + b_i h_di), over the inputs that have arrived (Eq. 8).
  Vector sum = Vector::Zero();
  double weight = 0.0;
  const double leader_weight = leader_link_.weight;
  if (leader_weight > 0.0 && has_desired_object_) {
    sum += leader_weight * objectShare(desired_object_);
    weight += leader_weight;
  }
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    const NeighbourSlot& s = neighbours_[k];
    const double link_weight = links_[k].weight;
    if (s.has_measured && link_weight > 0.0) {
      const CartesianState object =
          estimateObjectFromNeighbour(s.measured, config_.grasps[s.agent]);
      sum += link_weight * objectShare(object);
      weight += link_weight;
    }
  }
  return weight > 0.0 ? Vector(sum / weight) : Vector(Vector::Zero());
}

template <int Dof, int TaskDim>
const typename AgentController<Dof, TaskDim>::Output& AgentController<Dof, TaskDim>::step(
    const JointVector& q, const JointVector& qdot, double dt) noexcept {
  const GraspGeometry& own_grasp = config_.grasps[config_.agent_index];
  const bool hears_leader = leader_link_.weight > 0.0 && has_desired_object_;
  if (hears_leader) {
    desired_world_ = graspPointState(desired_object_, own_grasp);
  }

  if (shapes_reference_by_admittance_) {
    std::size_t count = 0;
    for (std::size_t k = 0; k < neighbours_.size(); ++k) {
      const NeighbourSlot& s = neighbours_[k];
      if (s.has_reference && links_[k].weight > 0.0) {
        admittance_inputs_[count].weight = links_[k].weight;
        admittance_inputs_[count].estimate =
            estimateReferenceFromNeighbour(s.reference, config_.grasps[s.agent], own_grasp);
        ++count;
      }
    }
    AdmittanceInputs in;
    in.leader_weight = hears_leader ? leader_link_.weight : 0.0;
    in.desired = desired_world_;
    in.neighbours = admittance_inputs_.data();
    in.neighbour_count = count;
    in.external_wrench = external_wrench_;
    reference_world_ = admittance_.step(in, dt);
  } else {
    reference_world_ = desired_world_;
  }

  if (computeTaskSpaceDynamics<Dof, TaskDim>(arm_, q, qdot, dynamics_) != TaskSpaceStatus::kOk) {
    // Safe action: hold the arm up against gravity and wait for a regular configuration.
    output_.joint_torque = arm_.gravity(q);
    output_.task_input.setZero();
    output_.status = AgentStepStatus::kSingular;
    return output_;
  }

  const FrameTransform& frame = config_.base_frame;
  CartesianState actual;
  actual.position = arm_.tipPosition(q);
  const CartesianState reference = frame.stateToFrame(reference_world_);
  actual.orientation = reference.orientation;  // unused by a translational task
  Wrench feedforward_world = Wrench::Zero();
  load_share_world_ = loadFeedforwardWorld();
  ramp_left_s_ = std::max(0.0, ramp_left_s_ - dt);
  feedforward_world.template head<TaskDim>() = load_share_world_;
  const Vector feedforward = taskWrench<TaskDim>(frame.wrenchToFrame(feedforward_world));

  const Vector external = taskWrench<TaskDim>(frame.wrenchToFrame(external_wrench_));
  output_.task_input = law_step_.computeInput(dynamics_, actual, reference, external, feedforward);
  output_.joint_torque = dynamics_.jacobian.transpose() * output_.task_input;
  if constexpr (Dof > TaskDim) {
    output_.joint_torque += dynamics_.null_space_torque;
  }
  output_.status = AgentStepStatus::kOk;
  return output_;
}

}  // namespace coop
