#pragma once
// ArmPlant and ArmController for an arm model class `Arm` (an ArmModel<Dof, 3>): what an arm
// kind's row builds. Each holds its arm models by value, so the plant and the controllers, which
// keep references to them, always have them; a holder is never moved (it lives behind a
// unique_ptr). Including this instantiates the plant and the controller for a new kind's joint
// count; the Phantom Omni's are the library's.

#include <utility>

#include "coop/core/control/agent_controller.hxx"
#include "coop/core/scenario/arm_kind.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/sim/cooperative_plant.hxx"

namespace coop {

/// A scenario's plant configuration for arms of Dof joints with the kind's friction and limits.
template <int Dof>
CooperativePlantConfig<Dof> plantConfigFor(const Scenario& s, JointFriction<Dof> friction,
                                           const TorqueLimits<Dof>& limits) {
  CooperativePlantConfig<Dof> c;
  for (const ScenarioAgent& a : s.agents) {
    c.agents.push_back({a.base_frame, a.grasp});
  }
  c.object = s.object;
  c.friction_enabled = s.plant_friction;
  c.friction = std::move(friction);
  c.friction.coulomb_smoothing_rad_s = s.coulomb_smoothing_rad_s;
  c.torque_limits = limits;
  c.substeps = s.physics_substeps;
  return c;
}

template <class Arm>
class ArmPlantOf final : public ArmPlant {
 public:
  static constexpr int kDof = Arm::kDof;
  /// `plant_arm` moves the plant (often model-error-scaled); `nominal_arm` is the controllers'.
  ArmPlantOf(Arm plant_arm, Arm nominal_arm, CooperativePlantConfig<kDof> config)
      : plant_arm_(std::move(plant_arm)),
        nominal_arm_(std::move(nominal_arm)),
        plant_(plant_arm_, std::move(config)) {}

  int initialize(const CartesianState& object) override { return plant_.initialize(object); }
  void step(const std::vector<JointValues>& torque, const Wrench& external,
            double dt_s) noexcept override {
    plant_.step(torque, external, dt_s);
  }
  const AgentMeasurement& measurement(std::size_t i) const noexcept override {
    return plant_.measurement(i);
  }
  const CartesianState& object() const noexcept override { return plant_.object(); }
  JointValues appliedTorque(std::size_t i) const noexcept override {
    return plant_.appliedTorque(i);
  }
  int saturatedJoints(std::size_t i) const noexcept override { return plant_.saturatedJoints(i); }
  Vec3 graspForce(std::size_t i) const noexcept override { return plant_.graspForce(i); }
  Vec3 internalForce(std::size_t i) const noexcept override { return plant_.internalForce(i); }
  double constraintViolation() const noexcept override { return plant_.constraintViolation(); }
  void releaseGrasp(std::size_t i) noexcept override { plant_.releaseGrasp(i); }
  bool holdsGrasp(std::size_t i) const noexcept override { return plant_.holdsGrasp(i); }
  JointValues nominalGravity(const JointValues& q) const noexcept override {
    return nominal_arm_.gravity(q);
  }

 private:
  Arm plant_arm_;
  Arm nominal_arm_;
  CooperativePlant<kDof> plant_;
};

template <class Arm>
class ArmControllerOf final : public ArmController {
 public:
  static constexpr int kDof = Arm::kDof;
  ArmControllerOf(Arm nominal_arm, const CommunicationGraph& graph, AgentControllerConfig config)
      : nominal_arm_(std::move(nominal_arm)), controller_(nominal_arm_, graph, std::move(config)) {
    command_.joint_torque.setZero(kDof);
  }

  void reset(const CartesianState& reference) noexcept override { controller_.reset(reference); }
  void setDesiredObject(const CartesianState& object) noexcept override {
    controller_.setDesiredObject(object);
  }
  bool setNeighbourReference(std::size_t j, const CartesianState& reference) noexcept override {
    return controller_.setNeighbourReference(j, reference);
  }
  bool setNeighbourMeasured(std::size_t j, const CartesianState& measured) noexcept override {
    return controller_.setNeighbourMeasured(j, measured);
  }
  void setExternalWrench(const Wrench& wrench) noexcept override {
    controller_.setExternalWrench(wrench);
  }
  bool markAgentLost(std::size_t j, const AgentLossRule& rule) noexcept override {
    return controller_.markAgentLost(j, rule);
  }
  bool markAgentBack(std::size_t j, const AgentLossRule& rule, double ramp_s) noexcept override {
    return controller_.markAgentBack(j, rule, ramp_s);
  }
  bool listensToLeader() const noexcept override { return controller_.listensToLeader(); }
  const CartesianState& referenceWorld() const noexcept override {
    return controller_.referenceWorld();
  }
  const Vec3& loadShareWorld() const noexcept override { return controller_.loadShareWorld(); }
  const ArmCommand& step(const AgentMeasurement& m, double dt_s) noexcept override {
    const auto& out = controller_.step(m.q_rad, m.qdot_rad_s, dt_s);
    command_.joint_torque = out.joint_torque;
    command_.status = out.status;
    return command_;
  }
  JointValues nominalGravity(const JointValues& q) const noexcept override {
    return nominal_arm_.gravity(q);
  }

 private:
  Arm nominal_arm_;
  AgentController<kDof, 3> controller_;
  ArmCommand command_;
};

}  // namespace coop
