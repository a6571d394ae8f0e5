#pragma once
// The paper's three-agent set-up (section IV.A) as controller configurations, for tests and
// benchmarks that need a realistic agent without reading a scenario file.

#include <cmath>
#include <memory>
#include <vector>

#include "coop/core/control/agent_controller.hpp"
#include "test_support.hpp"

namespace coop::test {

inline AgentControllerConfig paperAgentConfig(std::size_t agent, ControlLaw law) {
  const double r = 0.05;
  const Vec3 bases[3] = {Vec3(0, -2 * r, 0), Vec3(std::sqrt(3.0) * r, r, 0),
                         Vec3(-std::sqrt(3.0) * r, r, 0)};
  const double yaw[3] = {0.0, -2 * M_PI / 3, 2 * M_PI / 3};
  AgentControllerConfig c;
  c.agent_index = agent;
  c.law = law;
  c.admittance.inertia = Vec6::Constant(0.5);
  c.admittance.stiffness = Vec6::Constant(60.0);
  c.admittance.damping = Vec6::Constant(2.0 * std::sqrt(60.0));
  c.ntsm.alpha_numerator = 5;
  c.ntsm.alpha_denominator = 3;
  c.ntsm.beta = 1.0;
  c.ntsm.kappa = 10.0;
  c.ntsm.switching_sharpness = 200.0;
  c.grasps = paperGrasps();
  c.base_frame = FrameTransform(quaternionFromZyx(yaw[agent], 0, 0), bases[agent]);
  c.object.mass_kg = 0.1;
  c.object.inertia_body_kg_m2 = Vec3(6.25e-5, 6.25e-5, 1.25e-4).asDiagonal();
  return c;
}

inline CommunicationGraph centralizedGraph() {
  return CommunicationGraph({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {1, 1, 1});
}

inline CommunicationGraph chainGraph() {
  return CommunicationGraph({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {1, 0, 0});
}

inline CartesianState paperObjectAt(double t) {
  CartesianState o;
  o.position = Vec3(0.01 * std::sin(t), 0.01 * std::cos(t), 0.06);
  o.linear_velocity = Vec3(0.01 * std::cos(t), -0.01 * std::sin(t), 0.0);
  o.linear_acceleration = Vec3(-0.01 * std::sin(t), -0.01 * std::cos(t), 0.0);
  return o;
}

}  // namespace coop::test
