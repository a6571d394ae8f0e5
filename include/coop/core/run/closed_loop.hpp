#pragma once
// The paper's closed loop in one process: leader trajectory and force profile, N agent
// controllers exchanging references over the scenario's graph (through delay lines), and the
// cooperative plant. One call to step() is one control period, in a fixed order, so a run is
// deterministic: the same scenario gives bit-identical numbers.

#include <cstddef>
#include <memory>
#include <vector>

#include "coop/core/control/agent_controller.hpp"
#include "coop/core/control/communication_graph.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/sim/cooperative_plant.hpp"
#include "coop/core/sim/delay_line.hpp"
#include "coop/core/sim/force_profile.hpp"
#include "coop/core/sim/trajectory.hpp"

namespace coop {

/// What one agent did in the last control period (world frame unless named otherwise).
struct AgentRecord {
  CartesianState desired;                // x_di(t) from the leader's object trajectory (II.D)
  CartesianState reference;              // X_ri(t)
  Vec3 actual = Vec3::Zero();            // tip position at t
  Vec3 torque_commanded = Vec3::Zero();  // tau_i = J^T u_i [N m]
  Vec3 torque_applied = Vec3::Zero();    // after saturation
  int saturated_joints = 0;
  AgentStepStatus status = AgentStepStatus::kOk;
  Vec3 grasp_force = Vec3::Zero();     // force the tip applies to the object at t [N]
  Vec3 internal_force = Vec3::Zero();  // its null-space part [N]
};

/// Everything one control step produced, as a run folder records it. The in-process loop fills
/// it directly; a distributed run assembles it from the topics of one step.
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

class ClosedLoop {
 public:
  /// Throws ConfigError when the initial object pose cannot be grasped by some agent.
  explicit ClosedLoop(const Scenario& scenario);

  /// One control period: sense, communicate, control, integrate. Records describe time t,
  /// the state before the integration.
  void step() noexcept;

  double time() const noexcept { return static_cast<double>(steps_) * dt_; }
  std::size_t steps() const noexcept { return steps_; }
  std::size_t totalSteps() const noexcept { return total_steps_; }
  bool done() const noexcept { return steps_ >= total_steps_; }

  /// The last step, for the run folder.
  const StepRecord& record() const noexcept { return record_; }
  const AgentRecord& agent(std::size_t i) const noexcept { return record_.agents[i]; }
  std::size_t agentCount() const noexcept { return record_.agents.size(); }
  const CartesianState& objectActual() const noexcept { return record_.object_actual; }
  const Scenario& scenario() const noexcept { return scenario_; }
  const CooperativePlant& plant() const noexcept { return plant_; }
  /// Samples that did not fit in a delay line (its capacity was too small); 0 in a sound run.
  std::size_t droppedSamples() const noexcept { return dropped_samples_; }

 private:
  struct NeighbourSample {
    CartesianState reference;
    CartesianState measured;
  };
  struct Channel {
    std::size_t from;
    std::size_t to;
    DelayLine<NeighbourSample> line;
  };

  const Scenario& scenario_;
  double dt_;
  std::size_t total_steps_;
  std::size_t steps_ = 0;
  PhantomOmni nominal_arm_;
  PhantomOmni plant_arm_;
  CommunicationGraph graph_;
  WaypointTrajectory trajectory_;
  ForceProfile force_profile_;
  CooperativePlant plant_;
  std::vector<std::unique_ptr<AgentController<3>>> controllers_;
  std::vector<Channel> channels_;
  std::vector<GraspGeometry> grasps_;
  std::vector<Vec3> torques_;
  StepRecord record_;
  std::size_t dropped_samples_ = 0;
};

}  // namespace coop
