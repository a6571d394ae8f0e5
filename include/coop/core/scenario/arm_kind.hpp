#pragma once
// Arm kinds, declared once. A row names a kind (the scenario's `arm_kind`), gives its joint count,
// checks a grasp point against its workspace, and builds for a scenario the plant of the team's
// arms and one agent's controller over its nominal model. The loop's sides, the in-process run
// and every node reach them through ArmPlant and ArmController only, whose joint vectors are
// JointValues, so none of them knows an arm's joint count. The Phantom Omni is the shipped kind;
// another is a model (ArmModel<Dof, 3>) and a row (registerArmKind), as
// tests/core/test_redundant_arm.cpp adds a four-joint arm.

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "coop/core/control/agent_controller.hpp"
#include "coop/core/control/agent_loss.hpp"
#include "coop/core/control/communication_graph.hpp"
#include "coop/core/sim/cooperative_plant.hpp"

namespace coop {

struct Scenario;

/// The plant of a run's arms and the object (CooperativePlant), and the nominal model's gravity
/// for the safe torque.
class ArmPlant {
 public:
  virtual ~ArmPlant() = default;
  /// The index of an agent that cannot grasp the object at `object`, or -1.
  virtual int initialize(const CartesianState& object) = 0;
  virtual void step(const std::vector<JointValues>& commanded_torque_n_m,
                    const Wrench& external_wrench, double dt_s) noexcept = 0;
  virtual const AgentMeasurement& measurement(std::size_t i) const noexcept = 0;
  virtual const CartesianState& object() const noexcept = 0;
  virtual JointValues appliedTorque(std::size_t i) const noexcept = 0;
  virtual int saturatedJoints(std::size_t i) const noexcept = 0;
  virtual Vec3 graspForce(std::size_t i) const noexcept = 0;
  virtual Vec3 internalForce(std::size_t i) const noexcept = 0;
  virtual double constraintViolation() const noexcept = 0;
  virtual void releaseGrasp(std::size_t i) noexcept = 0;
  virtual bool holdsGrasp(std::size_t i) const noexcept = 0;
  /// Gravity compensation of the nominal model at q [N m]: the safe torque.
  virtual JointValues nominalGravity(const JointValues& q_rad) const noexcept = 0;
};

/// What one agent's controller step commands.
struct ArmCommand {
  JointValues joint_torque;  // [N m]
  AgentStepStatus status = AgentStepStatus::kOk;
};

/// One agent's AgentController over its arm's nominal model (agent_controller.hpp says what each
/// call means).
class ArmController {
 public:
  virtual ~ArmController() = default;
  virtual void reset(const CartesianState& initial_reference_world) noexcept = 0;
  virtual void setDesiredObject(const CartesianState& object_world) noexcept = 0;
  virtual bool setNeighbourReference(std::size_t agent,
                                     const CartesianState& reference_world) noexcept = 0;
  virtual bool setNeighbourMeasured(std::size_t agent,
                                    const CartesianState& measured_world) noexcept = 0;
  virtual void setExternalWrench(const Wrench& wrench_world) noexcept = 0;
  virtual bool markAgentLost(std::size_t agent, const AgentLossRule& rule) noexcept = 0;
  virtual bool markAgentBack(std::size_t agent, const AgentLossRule& rule,
                             double ramp_s) noexcept = 0;
  virtual bool listensToLeader() const noexcept = 0;
  virtual const CartesianState& referenceWorld() const noexcept = 0;
  virtual const Vec3& loadShareWorld() const noexcept = 0;
  virtual const ArmCommand& step(const AgentMeasurement& measurement, double dt_s) noexcept = 0;
  /// Gravity compensation of the nominal model at q [N m]: the safe action.
  virtual JointValues nominalGravity(const JointValues& q_rad) const noexcept = 0;
};

struct ArmKind {
  const char* name;  // the scenario's `arm_kind` word
  const char* description;
  int joint_count;
  /// Why agent `agent`'s arm cannot hold a grasp at `point_base_m` (its base frame), or "".
  std::string (*workspace_problem)(const Scenario& s, std::size_t agent, const Vec3& point_base_m);
  std::unique_ptr<ArmPlant> (*make_plant)(const Scenario& s);
  /// Throws std::invalid_argument when the scenario's gains or graph do not fit the law.
  std::unique_ptr<ArmController> (*make_controller)(const Scenario& s,
                                                    const CommunicationGraph& graph,
                                                    std::size_t agent);
};

/// Every kind, the shipped ones first.
const std::vector<ArmKind>& armKinds();
/// The kind named `name`; nullptr when there is none.
const ArmKind* findArmKind(const std::string& name) noexcept;
/// The kinds' names, nullptr-terminated, for the scenario schema's `arm_kind` row. The pointer
/// stays valid as kinds are added.
const char* const* armKindNames() noexcept;
/// Adds a kind before any scenario names it. Throws std::invalid_argument for a name taken, a
/// joint count outside [3, kMaxJoints] or a table already full.
void registerArmKind(const ArmKind& kind);

}  // namespace coop
