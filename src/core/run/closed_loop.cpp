#include "coop/core/run/closed_loop.hpp"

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

}  // namespace

ClosedLoop::ClosedLoop(const Scenario& scenario)
    : scenario_(scenario),
      dt_(scenario.controlPeriod()),
      total_steps_(
          static_cast<std::size_t>(std::llround(scenario.duration_s * scenario.control_rate_hz))),
      nominal_arm_(scenario.arm.parameters),
      plant_arm_(scenario.arm.parameters,
                 scenario.plant_model_error ? scenario.arm.plant_model_error_scale : 1.0),
      graph_(scenario.adjacency, scenario.leader),
      trajectory_(scenario.trajectory),
      force_profile_(scenario.pulses),
      plant_(plant_arm_, plantConfig(scenario)) {
  const std::size_t n = scenario.agentCount();
  for (const ScenarioAgent& a : scenario.agents) {
    grasps_.push_back(a.grasp);
  }
  const CartesianState start = trajectory_.sample(0.0);
  const int unreachable = plant_.initialize(start);
  if (unreachable >= 0) {
    throw ConfigError(scenario.path + ": trajectory.waypoints_m[0]: agent " +
                      std::to_string(unreachable) +
                      " cannot grasp the object at the first waypoint");
  }
  for (std::size_t i = 0; i < n; ++i) {
    controllers_.push_back(std::make_unique<AgentController<3>>(
        nominal_arm_, graph_, agentControllerConfig(scenario, i)));
    controllers_.back()->reset(graspPointState(start, grasps_[i]));
  }
  // One channel per directed edge j -> i of the graph. Without delays a sample sent at step k
  // is read at step k + 1, as over a network in lockstep.
  DelaySpec delay = scenario.delay;
  if (!scenario.delay_enabled) {
    delay.mean_s = 0.0;
    delay.amplitude_s = 0.0;
  }
  const auto capacity =
      static_cast<std::size_t>(std::ceil((delay.mean_s + delay.amplitude_s) / dt_)) + 4;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j : graph_.neighbours(i)) {
      channels_.push_back(
          Channel{j, i, DelayLine<NeighbourSample>(delay, channels_.size(), capacity)});
    }
  }
  torques_.assign(n, Vec3::Zero());
  record_.agents.resize(n);
}

void ClosedLoop::step() noexcept {
  const double t = time();
  record_.step = steps_;
  record_.time_s = t;
  record_.object_desired = trajectory_.sample(t);
  record_.object_actual = plant_.object();
  record_.external_force = force_profile_.force(t);
  record_.force_active = force_profile_.active(t);
  record_.constraint_violation_m = plant_.constraintViolation();
  Wrench external = Wrench::Zero();
  external.head<3>() = record_.external_force;

  for (Channel& c : channels_) {
    if (const NeighbourSample* sample = c.line.receive(t)) {
      controllers_[c.to]->setNeighbourReference(c.from, sample->reference);
      controllers_[c.to]->setNeighbourMeasured(c.from, sample->measured);
    }
  }
  const std::size_t n = controllers_.size();
  for (std::size_t i = 0; i < n; ++i) {
    AgentController<3>& controller = *controllers_[i];
    const AgentMeasurement& m = plant_.measurement(i);
    controller.setDesiredObject(record_.object_desired);
    // h_ei: agent i's block of G^+ h_e, as a force sensor at the handle would split it.
    controller.setExternalWrench(externalWrenchShare(record_.object_actual, grasps_, external, i));
    const AgentStepOutput<3>& out = controller.step(m.q_rad, m.qdot_rad_s, dt_);
    torques_[i] = out.joint_torque;
    AgentRecord& r = record_.agents[i];
    r.desired = graspPointState(record_.object_desired, grasps_[i]);
    r.reference = controller.referenceWorld();
    r.actual = m.tip.position;
    r.torque_commanded = out.joint_torque;
    r.status = out.status;
    r.grasp_force = plant_.graspForce(i);
    r.internal_force = plant_.internalForce(i);
  }
  for (Channel& c : channels_) {
    const NeighbourSample sample{controllers_[c.from]->referenceWorld(), plant_.measurement(c.from).tip};
    if (!c.line.send(t, sample)) {
      ++dropped_samples_;
    }
  }
  plant_.step(torques_, external, dt_);
  for (std::size_t i = 0; i < n; ++i) {
    record_.agents[i].torque_applied = plant_.appliedTorque(i);
    record_.agents[i].saturated_joints = plant_.saturatedJoints(i);
  }
  ++steps_;
}

}  // namespace coop
