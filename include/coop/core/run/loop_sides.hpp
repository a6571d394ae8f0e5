#pragma once
// The two sides of the closed loop, shared by the in-process loop and the distributed runtime,
// so both compute the same numbers in the same order:
//   PlantSide: the leader's trajectory, the external force and the plant (the simulator's part);
//   AgentSide: one agent's controller and the delay lines of the channels it hears.
// A step is: plant.beginStep(k); each agent's step with what it received; plant.endStep.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "coop/core/control/agent_controller.hpp"
#include "coop/core/control/communication_graph.hpp"
#include "coop/core/scenario/arm_kind.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/sim/delay_line.hpp"
#include "coop/core/sim/force_profile.hpp"
#include "coop/core/sim/trajectory.hpp"

namespace coop {

/// What one agent did in a control period (world frame unless named otherwise).
struct AgentRecord {
  CartesianState desired;        // x_di(t) from the leader's object trajectory (II.D)
  CartesianState reference;      // X_ri(t)
  Vec3 actual = Vec3::Zero();    // tip position at t
  JointValues torque_commanded;  // tau_i = J^T u_i [N m], one per joint of the arm
  JointValues torque_applied;    // after saturation
  int saturated_joints = 0;
  AgentStepStatus status = AgentStepStatus::kOk;
  // The simulator held the arm on its safe torque: no command came within the stale limit.
  bool simulator_safe_torque = false;
  Vec3 grasp_force = Vec3::Zero();     // force the tip applies to the object at t [N]
  Vec3 internal_force = Vec3::Zero();  // its null-space part [N]
};

/// Everything one control step produced, as a run folder records it.
struct StepRecord {
  std::size_t step = 0;
  double time_s = 0.0;
  CartesianState object_desired;
  CartesianState object_actual;
  Vec3 external_force = Vec3::Zero();
  bool force_active = false;
  double constraint_violation_m = 0.0;
  std::vector<AgentRecord> agents;
};

/// What agent j sends its neighbours each step: its reference X_rj and measured state X_j.
struct NeighbourSample {
  CartesianState reference;
  CartesianState measured;
};

/// Each agent's grasp geometry, in agent order.
std::vector<GraspGeometry> graspsOf(const Scenario& s);

/// The plant's part of agent i's record at the start of a step: where the grasp should be
/// (from the leader's object) and where the tip is. Every side composes records this way.
void recordAgentPlant(const CartesianState& object_desired, const GraspGeometry& grasp,
                      const Vec3& tip_position, AgentRecord& record) noexcept;
/// The controller's part of an agent's record: what it commanded, and from which reference.
void recordAgentCommand(const CartesianState& reference, const JointValues& torque,
                        AgentStepStatus status, AgentRecord& record) noexcept;

/// The torque an arm gets over step k, the rule of every run: the newest command while it is at
/// most `stale_periods` steps old, the safe torque after that. In process every command is the
/// step's own; over a network a late or lost one is held, then replaced.
class CommandHold {
 public:
  enum class Source {
    kFresh,  // the command computed for step k itself
    kHeld,   // an older one, within the stale limit
    kSafe,   // none within the limit: the safe torque
  };
  explicit CommandHold(std::uint64_t stale_periods) noexcept : stale_periods_(stale_periods) {}
  /// A command computed for step `for_step`; an older one than held is ignored.
  void accept(std::uint64_t for_step, const JointValues& torque) noexcept;
  /// The torque over step k, `safe` when the hold has nothing recent enough.
  Source torqueFor(std::uint64_t k, const JointValues& safe, JointValues& torque) const noexcept;
  bool hasCommand() const noexcept { return has_command_; }
  std::uint64_t newestStep() const noexcept { return newest_step_; }

 private:
  std::uint64_t stale_periods_;
  bool has_command_ = false;
  std::uint64_t newest_step_ = 0;
  JointValues torque_;
};

/// Time of step k [s]: k dt, computed one way everywhere so all sides agree to the bit.
inline double stepTime(const Scenario& s, std::size_t k) noexcept {
  return static_cast<double>(k) * s.controlPeriod();
}
std::size_t totalSteps(const Scenario& s) noexcept;

class PlantSide {
 public:
  /// Throws ConfigError when some agent cannot grasp the object at the first waypoint.
  explicit PlantSide(const Scenario& scenario);

  /// Step k begins: the leader's desired object, the external force and every sensor at t_k.
  void beginStep(std::size_t k) noexcept;
  const CartesianState& desiredObject() const noexcept { return record_.object_desired; }
  const AgentMeasurement& measurement(std::size_t i) const noexcept {
    return plant_->measurement(i);
  }
  /// h_ei at t_k (world frame).
  const Wrench& externalWrench(std::size_t i) const noexcept { return wrench_shares_[i]; }

  /// Step k ends: integrate over one period with the agents' torques (saturated here).
  void endStep(const std::vector<JointValues>& commanded_torque) noexcept;

  /// The plant's part of step k's record (the agents' desired, reference, commanded torque and
  /// status are the agents' to fill); complete after endStep.
  StepRecord& record() noexcept { return record_; }
  const StepRecord& record() const noexcept { return record_; }
  /// The arm kind's plant of the team and the object.
  const ArmPlant& plant() const noexcept { return *plant_; }
  /// The safe action when an agent's command is missing: gravity compensation of the nominal
  /// model at the present joint angles [N m].
  JointValues safeTorque(std::size_t i) const noexcept;
  JointValues appliedTorque(std::size_t i) const noexcept { return plant_->appliedTorque(i); }
  /// Arm i lets go of the object (the release variant of an agent loss): the plant drops its
  /// constraint and the external wrench is split over the arms that still hold.
  void releaseGrasp(std::size_t i) noexcept;

 private:
  const Scenario& scenario_;
  WaypointTrajectory trajectory_;
  ForceProfile force_profile_;
  std::unique_ptr<ArmPlant> plant_;
  std::vector<GraspGeometry> grasps_;
  std::vector<Wrench> wrench_shares_;
  CarrierMask holding_;  // arm i still holds the object
  bool all_holding_ = true;
  Wrench external_ = Wrench::Zero();
  StepRecord record_;
};

class AgentSide {
 public:
  /// Agent `agent`'s controller over the scenario's arm kind. Throws std::invalid_argument when
  /// the gains or the graph do not fit the control law.
  AgentSide(const Scenario& scenario, const CommunicationGraph& graph, std::size_t agent);

  /// A sample agent `from` sent at its step time `send_time_s`; it is delivered through the
  /// channel's delay line. Returns false when it is not a neighbour or the line is full.
  bool receive(std::size_t from, double send_time_s, const NeighbourSample& sample) noexcept;

  /// Step at t: drains the delay lines, sets the inputs (desired object only when this agent
  /// hears the leader) and runs the controller. Fills the agent's part of `record`.
  const ArmCommand& step(double t_s, const AgentMeasurement& measurement,
                         const CartesianState& desired_object, const Wrench& external_wrench,
                         AgentRecord& record) noexcept;

  /// What this agent sends its neighbours after a step.
  NeighbourSample outgoing(const AgentMeasurement& measurement) const noexcept {
    return {controller_->referenceWorld(), measurement.tip};
  }
  /// The safe action when the agent has no fresh state: gravity compensation of its nominal
  /// arm at the last measured joint angles [N m]. Fills the record's controller part.
  JointValues safeAction(const AgentMeasurement& measurement, AgentRecord& record) const noexcept;
  /// Agent j is lost: the controller follows the agent-loss rule (docs/faults_model.md).
  void agentLost(std::size_t j, const AgentLossRule& rule) noexcept {
    controller_->markAgentLost(j, rule);
  }
  /// Restarts the controller's reference at `reference_world` (an agent rejoining a carry).
  void resetReference(const CartesianState& reference_world) noexcept {
    controller_->reset(reference_world);
  }
  /// Agent j, lost, is heard again: it carries its share again, taken back over `ramp_s`.
  void agentBack(std::size_t j, const AgentLossRule& rule, double ramp_s) noexcept {
    controller_->markAgentBack(j, rule, ramp_s);
  }
  const ArmController& controller() const noexcept { return *controller_; }
  /// b_i > 0 in the graph: the agent subscribes to the leader's desired object.
  bool hearsLeader() const noexcept { return hears_leader_; }
  const std::vector<std::size_t>& neighbours() const noexcept { return neighbours_; }

 private:
  std::size_t agent_;
  double dt_;
  bool hears_leader_;
  std::vector<std::size_t> neighbours_;
  GraspGeometry grasp_;
  std::unique_ptr<ArmController> controller_;
  std::vector<DelayLine<NeighbourSample>> lines_;  // one per neighbour, in neighbours_ order
};

}  // namespace coop
