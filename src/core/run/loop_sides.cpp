#include "coop/core/run/loop_sides.hpp"

#include <cmath>

#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {

std::vector<GraspGeometry> graspsOf(const Scenario& s) {
  std::vector<GraspGeometry> g;
  for (const ScenarioAgent& a : s.agents) {
    g.push_back(a.grasp);
  }
  return g;
}

void recordAgentPlant(const CartesianState& object_desired, const GraspGeometry& grasp,
                      const Vec3& tip_position, AgentRecord& record) noexcept {
  record.desired = graspPointState(object_desired, grasp);
  record.actual = tip_position;
}

void recordAgentCommand(const CartesianState& reference, const JointValues& torque,
                        AgentStepStatus status, AgentRecord& record) noexcept {
  record.reference = reference;
  record.torque_commanded = torque;
  record.status = status;
}

void CommandHold::accept(std::uint64_t for_step, const JointValues& torque) noexcept {
  if (!has_command_ || for_step >= newest_step_) {
    has_command_ = true;
    newest_step_ = for_step;
    torque_ = torque;
  }
}

CommandHold::Source CommandHold::torqueFor(std::uint64_t k, const JointValues& safe,
                                           JointValues& torque) const noexcept {
  if (!has_command_ || newest_step_ + stale_periods_ < k) {
    torque = safe;
    return Source::kSafe;
  }
  torque = torque_;
  return newest_step_ >= k ? Source::kFresh : Source::kHeld;
}

std::size_t totalSteps(const Scenario& s) noexcept {
  return static_cast<std::size_t>(std::llround(s.duration_s * s.control_rate_hz));
}

PlantSide::PlantSide(const Scenario& scenario)
    : scenario_(scenario),
      trajectory_(scenario.trajectory),
      force_profile_(scenario.pulses),
      plant_(scenario.armKind().make_plant(scenario)),
      grasps_(graspsOf(scenario)) {
  const int unreachable = plant_->initialize(trajectory_.sample(0.0));
  if (unreachable >= 0) {
    throw ConfigError(scenario.path + ": trajectory.waypoints_m[0]: agent " +
                      std::to_string(unreachable) +
                      " cannot grasp the object at the first waypoint");
  }
  wrench_shares_.assign(scenario.agentCount(), Wrench::Zero());
  holding_.assign(scenario.agentCount(), 1);
  record_.agents.resize(scenario.agentCount());
  for (AgentRecord& r : record_.agents) {
    r.torque_commanded.setZero(scenario.jointCount());
    r.torque_applied.setZero(scenario.jointCount());
  }
}

void PlantSide::beginStep(std::size_t k) noexcept {
  const double t = stepTime(scenario_, k);
  record_.step = k;
  record_.time_s = t;
  record_.object_desired = trajectory_.sample(t);
  record_.object_actual = plant_->object();
  record_.external_force = force_profile_.force(t);
  record_.force_active = force_profile_.active(t);
  record_.constraint_violation_m = plant_->constraintViolation();
  external_.setZero();
  external_.head<3>() = record_.external_force;
  // Each agent senses its block of G^+ h_e (externalWrenchShare), all from one solve.
  if (all_holding_) {
    distributeWrenchToAll(record_.object_actual.orientation, grasps_, external_, wrench_shares_);
  }
  for (std::size_t i = 0; i < wrench_shares_.size(); ++i) {
    if (!all_holding_) {
      wrench_shares_[i] = carrierShare(record_.object_actual.orientation, grasps_, holding_,
                                       GraspContact::kRigid, external_, i);
    }
    AgentRecord& r = record_.agents[i];
    recordAgentPlant(record_.object_desired, grasps_[i], plant_->measurement(i).tip.position, r);
    r.grasp_force = plant_->graspForce(i);
    r.internal_force = plant_->internalForce(i);
  }
}

void PlantSide::endStep(const std::vector<JointValues>& commanded_torque) noexcept {
  plant_->step(commanded_torque, external_, scenario_.controlPeriod());
  for (std::size_t i = 0; i < record_.agents.size(); ++i) {
    record_.agents[i].torque_applied = plant_->appliedTorque(i);
    record_.agents[i].saturated_joints = plant_->saturatedJoints(i);
  }
}

void PlantSide::releaseGrasp(std::size_t i) noexcept {
  plant_->releaseGrasp(i);
  holding_[i] = 0;
  all_holding_ = false;
}

JointValues PlantSide::safeTorque(std::size_t i) const noexcept {
  return plant_->nominalGravity(plant_->measurement(i).q_rad);
}

AgentSide::AgentSide(const Scenario& scenario, const CommunicationGraph& graph, std::size_t agent)
    : agent_(agent),
      dt_(scenario.controlPeriod()),
      hears_leader_(graph.leader(agent) > 0.0),
      neighbours_(graph.neighbours(agent)),
      grasp_(scenario.agents[agent].grasp),
      controller_(scenario.armKind().make_controller(scenario, graph, agent)) {
  controller_->reset(graspPointState(WaypointTrajectory(scenario.trajectory).sample(0.0), grasp_));
  DelaySpec delay = scenario.delay;
  if (!scenario.delay_enabled) {
    delay.mean_s = 0.0;
    delay.amplitude_s = 0.0;
  }
  const auto capacity = static_cast<std::size_t>(std::ceil((delay.mean_s + delay.amplitude_s) *
                                                           scenario.control_rate_hz)) +
                        4;
  // Channels are numbered over the whole graph (agent i, then its neighbours in order), so each
  // draws its own delay from the seed whichever process runs it.
  std::size_t channel = 0;
  for (std::size_t i = 0; i < agent; ++i) {
    channel += graph.neighbours(i).size();
  }
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    lines_.emplace_back(delay, channel + k, capacity);
  }
}

bool AgentSide::receive(std::size_t from, double send_time_s,
                        const NeighbourSample& sample) noexcept {
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    if (neighbours_[k] == from) {
      return lines_[k].send(send_time_s, sample);
    }
  }
  return false;
}

const ArmCommand& AgentSide::step(double t, const AgentMeasurement& m,
                                  const CartesianState& desired_object,
                                  const Wrench& external_wrench, AgentRecord& record) noexcept {
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    if (const NeighbourSample* sample = lines_[k].receive(t)) {
      controller_->setNeighbourReference(neighbours_[k], sample->reference);
      controller_->setNeighbourMeasured(neighbours_[k], sample->measured);
    }
  }
  if (controller_->listensToLeader()) {
    controller_->setDesiredObject(desired_object);
  }
  controller_->setExternalWrench(external_wrench);
  const ArmCommand& out = controller_->step(m, dt_);
  recordAgentCommand(controller_->referenceWorld(), out.joint_torque, out.status, record);
  return out;
}

JointValues AgentSide::safeAction(const AgentMeasurement& m, AgentRecord& record) const noexcept {
  const JointValues torque = controller_->nominalGravity(m.q_rad);
  recordAgentCommand(controller_->referenceWorld(), torque, AgentStepStatus::kStale, record);
  return torque;
}

}  // namespace coop
