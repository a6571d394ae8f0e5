#include "coop/core/run/loop_sides.hpp"

#include <cmath>

#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {
namespace {

CooperativePlantConfig plantConfig(const Scenario& s) {
  CooperativePlantConfig c;
  for (const ScenarioAgent& a : s.agents) {
    c.agents.push_back({a.base_frame, a.grasp});
  }
  c.object = s.object;
  c.friction_enabled = s.plant_friction;
  c.friction = s.arm.friction;
  c.friction.coulomb_smoothing_rad_s = s.coulomb_smoothing_rad_s;
  c.torque_limits = s.arm.torque_limits;
  c.substeps = s.physics_substeps;
  return c;
}

std::vector<GraspGeometry> graspsOf(const Scenario& s) {
  std::vector<GraspGeometry> g;
  for (const ScenarioAgent& a : s.agents) {
    g.push_back(a.grasp);
  }
  return g;
}

}  // namespace

std::size_t totalSteps(const Scenario& s) noexcept {
  return static_cast<std::size_t>(std::llround(s.duration_s * s.control_rate_hz));
}

PlantSide::PlantSide(const Scenario& scenario)
    : scenario_(scenario),
      plant_arm_(scenario.arm.parameters,
                 scenario.plant_model_error ? scenario.arm.plant_model_error_scale : 1.0),
      nominal_arm_(scenario.arm.parameters),
      trajectory_(scenario.trajectory),
      force_profile_(scenario.pulses),
      plant_(plant_arm_, plantConfig(scenario)),
      grasps_(graspsOf(scenario)) {
  const int unreachable = plant_.initialize(trajectory_.sample(0.0));
  if (unreachable >= 0) {
    throw ConfigError(scenario.path + ": trajectory.waypoints_m[0]: agent " +
                      std::to_string(unreachable) +
                      " cannot grasp the object at the first waypoint");
  }
  wrench_shares_.assign(scenario.agentCount(), Wrench::Zero());
  record_.agents.resize(scenario.agentCount());
}

void PlantSide::beginStep(std::size_t k) noexcept {
  const double t = stepTime(scenario_, k);
  record_.step = k;
  record_.time_s = t;
  record_.object_desired = trajectory_.sample(t);
  record_.object_actual = plant_.object();
  record_.external_force = force_profile_.force(t);
  record_.force_active = force_profile_.active(t);
  record_.constraint_violation_m = plant_.constraintViolation();
  external_.setZero();
  external_.head<3>() = record_.external_force;
  for (std::size_t i = 0; i < wrench_shares_.size(); ++i) {
    wrench_shares_[i] = externalWrenchShare(record_.object_actual, grasps_, external_, i);
    AgentRecord& r = record_.agents[i];
    r.desired = graspPointState(record_.object_desired, grasps_[i]);
    r.actual = plant_.measurement(i).tip.position;
    r.grasp_force = plant_.graspForce(i);
    r.internal_force = plant_.internalForce(i);
  }
}

void PlantSide::endStep(const std::vector<Vec3>& commanded_torque) noexcept {
  plant_.step(commanded_torque, external_, scenario_.controlPeriod());
  for (std::size_t i = 0; i < record_.agents.size(); ++i) {
    record_.agents[i].torque_applied = plant_.appliedTorque(i);
    record_.agents[i].saturated_joints = plant_.saturatedJoints(i);
  }
}

Vec3 PlantSide::safeTorque(std::size_t i) const noexcept {
  return nominal_arm_.gravity(plant_.measurement(i).q_rad);
}

AgentSide::AgentSide(const Scenario& scenario, const PhantomOmni& nominal_arm,
                     const CommunicationGraph& graph, std::size_t agent)
    : agent_(agent),
      dt_(scenario.controlPeriod()),
      hears_leader_(graph.leader(agent) > 0.0),
      neighbours_(graph.neighbours(agent)),
      grasp_(scenario.agents[agent].grasp),
      controller_(nominal_arm, graph, agentControllerConfig(scenario, agent)) {
  controller_.reset(graspPointState(WaypointTrajectory(scenario.trajectory).sample(0.0), grasp_));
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

const AgentStepOutput<3>& AgentSide::step(double t, const AgentMeasurement& m,
                                          const CartesianState& desired_object,
                                          const Wrench& external_wrench,
                                          AgentRecord& record) noexcept {
  for (std::size_t k = 0; k < neighbours_.size(); ++k) {
    if (const NeighbourSample* sample = lines_[k].receive(t)) {
      controller_.setNeighbourReference(neighbours_[k], sample->reference);
      controller_.setNeighbourMeasured(neighbours_[k], sample->measured);
    }
  }
  if (hears_leader_) {
    controller_.setDesiredObject(desired_object);
  }
  controller_.setExternalWrench(external_wrench);
  const AgentStepOutput<3>& out = controller_.step(m.q_rad, m.qdot_rad_s, dt_);
  record.reference = controller_.referenceWorld();
  record.torque_commanded = out.joint_torque;
  record.status = out.status;
  return out;
}

}  // namespace coop
