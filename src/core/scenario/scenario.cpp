#include "coop/core/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/math/quaternion.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

Quat fromXyzAngles(const Vec3& angles_rad) {
  return quaternionFromZyx(angles_rad.z(), angles_rad.y(), angles_rad.x());
}

Vec6 positiveSix(const YamlNode& node, const std::string& key) {
  const std::vector<double> v = node.numbers(key);
  if (v.size() != 6) {
    node.fail(key, "expected 6 numbers (x, y, z, rx, ry, rz), found " + std::to_string(v.size()));
  }
  Vec6 out;
  for (int k = 0; k < 6; ++k) {
    if (!(v[static_cast<std::size_t>(k)] > 0.0)) {
      std::ostringstream m;
      m << "must be positive, found " << v[static_cast<std::size_t>(k)];
      node.fail(key + "[" + std::to_string(k) + "]", m.str());
    }
    out(k) = v[static_cast<std::size_t>(k)];
  }
  return out;
}

// Rethrows a room's own std::invalid_argument as a ConfigError naming the file and section.
template <typename F>
void inSection(const YamlNode& node, const std::string& key, F&& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    node.fail(key, e.what());
  }
}

void loadAgents(const YamlNode& root, Scenario& s) {
  const YamlNode list = root.child("agents");
  const std::size_t n = list.sequenceSize();
  if (n == 0 || n > 8) {
    root.fail("agents", "expected 1 to 8 agents, found " + std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const YamlNode a = list.element(i);
    a.allowOnly(
        {"base_position_m", "base_rotation_xyz_rad", "grasp_offset_m", "grasp_rotation_xyz_rad"});
    ScenarioAgent agent;
    agent.base_position_m = a.vec3("base_position_m");
    agent.base_rotation_xyz_rad = a.vec3("base_rotation_xyz_rad");
    agent.grasp_offset_m = a.vec3("grasp_offset_m");
    agent.grasp_rotation_xyz_rad = a.vec3("grasp_rotation_xyz_rad");
    agent.base_frame =
        FrameTransform(fromXyzAngles(agent.base_rotation_xyz_rad), agent.base_position_m);
    agent.grasp.offset_object_m = agent.grasp_offset_m;
    agent.grasp.relative_orientation = fromXyzAngles(agent.grasp_rotation_xyz_rad);
    s.agents.push_back(agent);
  }
}

void loadGraph(const YamlNode& root, Scenario& s) {
  const YamlNode graph = root.child("graph");
  graph.allowOnly({"leader", "adjacency"});
  s.leader = graph.numbers("leader");
  const YamlNode rows = graph.child("adjacency");
  for (std::size_t i = 0; i < rows.sequenceSize(); ++i) {
    std::vector<double> values;
    const std::string key = "[" + std::to_string(i) + "]";
    const YAML::Node raw = rows.raw()[i];
    if (!raw.IsSequence()) {
      rows.fail(key, "expected a list of weights");
    }
    for (std::size_t j = 0; j < raw.size(); ++j) {
      double w = 0.0;
      if (!raw[j].IsScalar() || !YAML::convert<double>::decode(raw[j], w)) {
        rows.fail(key + "[" + std::to_string(j) + "]", "expected a number");
      }
      values.push_back(w);
    }
    s.adjacency.push_back(values);
  }
  if (s.leader.size() != s.agents.size()) {
    graph.fail("leader", "has " + std::to_string(s.leader.size()) + " entries for " +
                             std::to_string(s.agents.size()) + " agents");
  }
  inSection(graph, "", [&] { CommunicationGraph check(s.adjacency, s.leader); });
}

void loadTrajectory(const YamlNode& root, Scenario& s) {
  const YamlNode t = root.child("trajectory");
  t.allowOnly({"waypoints_m", "max_speed_m_s", "max_acceleration_m_s2", "initial_hold_s",
               "waypoint_hold_s", "return_to_start", "final_hold_s"});
  const YamlNode points = t.child("waypoints_m");
  for (std::size_t k = 0; k < points.sequenceSize(); ++k) {
    const YAML::Node raw = points.raw()[k];
    const std::string key = "[" + std::to_string(k) + "]";
    if (!raw.IsSequence() || raw.size() != 3) {
      points.fail(key, "expected [x, y, z]");
    }
    Vec3 p;
    for (int c = 0; c < 3; ++c) {
      if (!raw[c].IsScalar() || !YAML::convert<double>::decode(raw[c], p(c)) ||
          !std::isfinite(p(c))) {
        points.fail(key + "[" + std::to_string(c) + "]", "expected a finite number");
      }
    }
    s.trajectory.waypoints_m.push_back(p);
  }
  s.trajectory.max_speed_m_s = t.positive("max_speed_m_s");
  s.trajectory.max_acceleration_m_s2 = t.positive("max_acceleration_m_s2");
  s.trajectory.initial_hold_s = t.nonNegative("initial_hold_s");
  s.trajectory.waypoint_hold_s = t.nonNegative("waypoint_hold_s");
  s.trajectory.return_to_start = t.boolean("return_to_start");
  s.trajectory.final_hold_s = t.nonNegative("final_hold_s");
  s.trajectory.orientation = fromXyzAngles(s.object_rotation_xyz_deg * kDegToRad);
  inSection(t, "", [&] { WaypointTrajectory check(s.trajectory); });
}

void loadForces(const YamlNode& root, Scenario& s) {
  const YamlNode f = root.child("external_force");
  f.allowOnly({"pulses", "sensing", "settle_window_s"});
  const std::string sensing = f.text("sensing");
  if (sensing != "grasp_share") {
    f.fail("sensing", "'" + sensing + "' is not one of: grasp_share");
  }
  s.settle_window_s = f.positive("settle_window_s");
  const YamlNode pulses = f.child("pulses");
  for (std::size_t k = 0; k < pulses.sequenceSize(); ++k) {
    const YamlNode p = pulses.element(k);
    p.allowOnly({"start_s", "duration_s", "ramp_s", "force_n"});
    ForcePulse pulse;
    pulse.start_s = p.nonNegative("start_s");
    pulse.duration_s = p.positive("duration_s");
    pulse.ramp_s = p.nonNegative("ramp_s");
    pulse.force_n = p.vec3("force_n");
    if (pulse.ramp_s > pulse.duration_s / 2) {
      p.fail("ramp_s", "is longer than half of duration_s");
    }
    if (pulse.duration_s - 2 * pulse.ramp_s < s.settle_window_s) {
      p.fail("duration_s", "leaves a plateau shorter than settle_window_s");
    }
    s.pulses.push_back(pulse);
  }
  inSection(f, "pulses", [&] { ForceProfile check(s.pulses); });
}

// mean_s, amplitude_s, period_range_s and seed of a delay block.
DelaySpec delaySpec(const YamlNode& d) {
  DelaySpec spec;
  spec.mean_s = d.nonNegative("mean_s");
  spec.amplitude_s = d.nonNegative("amplitude_s");
  const std::vector<double> period = d.numbers("period_range_s");
  if (period.size() != 2 || !(period[0] > 0.0) || !(period[0] <= period[1])) {
    d.fail("period_range_s", "expected [min, max] with 0 < min <= max");
  }
  spec.min_period_s = period[0];
  spec.max_period_s = period[1];
  const int seed = d.integer("seed");
  if (seed < 0) {
    d.fail("seed", "must not be negative");
  }
  spec.seed = static_cast<std::uint64_t>(seed);
  if (spec.amplitude_s > spec.mean_s) {
    d.fail("amplitude_s", "exceeds mean_s: the delay would become negative");
  }
  // Samples keep their order only while the delay changes slower than time itself.
  if (2 * M_PI * spec.amplitude_s / spec.min_period_s >= 1.0) {
    d.fail("amplitude_s", "varies too fast for period_range_s (2 pi amplitude / min period >= 1)");
  }
  return spec;
}

void loadDelay(const YamlNode& root, Scenario& s) {
  const YamlNode d = root.child("communication_delay");
  d.allowOnly({"enabled", "mean_s", "amplitude_s", "period_range_s", "seed"});
  s.delay_enabled = d.boolean("enabled");
  s.delay = delaySpec(d);
}

void checkWorkspace(const YamlNode& root, const Scenario& s) {
  const PhantomOmni arm(s.arm.parameters);
  const Quat orientation = s.trajectory.orientation;
  for (std::size_t k = 0; k < s.trajectory.waypoints_m.size(); ++k) {
    for (std::size_t i = 0; i < s.agents.size(); ++i) {
      const Vec3 grasp_world =
          s.trajectory.waypoints_m[k] + orientation * s.agents[i].grasp_offset_m;
      const Vec3 local = s.agents[i].base_frame.pointToFrame(grasp_world);
      Vec3 q = Vec3::Zero();
      std::ostringstream where;
      where << "[" << k << "]";
      std::ostringstream problem;
      problem << "outside the workspace: agent " << i << " would hold its grasp at (" << local.x()
              << ", " << local.y() << ", " << local.z() << ") m in its frame, ";
      if (!arm.inverseKinematics(local, q)) {
        problem << "out of reach";
        root.child("trajectory").child("waypoints_m").fail(where.str(), problem.str());
      }
      const double elbow = q(2) - q(1);
      if (elbow < s.arm.elbow_relative_min_rad || elbow > s.arm.elbow_relative_max_rad) {
        problem << "needing an elbow angle q3 - q2 = " << elbow << " rad beyond the stops";
        root.child("trajectory").child("waypoints_m").fail(where.str(), problem.str());
      }
      if (!(std::abs(arm.jacobian(q).determinant()) >= 100 * arm.minJacobianDeterminant())) {
        problem << "too close to a singular pose";
        root.child("trajectory").child("waypoints_m").fail(where.str(), problem.str());
      }
    }
  }
}

std::vector<int> cpuList(const YamlNode& r, const char* key) {
  std::vector<int> cpus;
  for (double c : r.numbers(key)) {
    if (c < 0.0 || c >= 1024.0 || c != std::floor(c)) {
      r.fail(key, "expected CPU numbers 0 .. 1023, found " + std::to_string(c));
    }
    cpus.push_back(static_cast<int>(c));
  }
  return cpus;
}

void loadRealTimePriorities(const YamlNode& r, Scenario::RealTime& rt) {
  rt.simulator_priority = r.integer("simulator_priority");
  rt.agent_priority = r.integer("agent_priority");
  rt.recorder_priority = r.integer("recorder_priority");
  for (const auto& [key, value] :
       {std::pair<const char*, int>{"simulator_priority", rt.simulator_priority},
        {"agent_priority", rt.agent_priority},
        {"recorder_priority", rt.recorder_priority}}) {
    if (value < 1 || value > 99) {
      r.fail(key, "must be a SCHED_FIFO priority in 1 .. 99, found " + std::to_string(value));
    }
  }
  if (rt.recorder_priority >= std::min(rt.agent_priority, rt.simulator_priority)) {
    r.fail("recorder_priority", "must be below the control path's priorities (simulator " +
                                    std::to_string(rt.simulator_priority) + ", agents " +
                                    std::to_string(rt.agent_priority) + "), found " +
                                    std::to_string(rt.recorder_priority));
  }
  const std::string threads = r.text("participant_threads");
  if (threads != "inherit" && threads != "set_after") {
    r.fail("participant_threads", "expected inherit or set_after, found '" + threads + "'");
  }
  rt.participant_threads = threads == "inherit" ? Scenario::RealTime::ThreadPriority::kInherit
                                                : Scenario::RealTime::ThreadPriority::kSetAfter;
}

// The sensor topics (state, external wrench) at the control rate or an integer fraction of it.
void loadSensorRate(const YamlNode& r, Scenario& s) {
  const double rate = r.positive("sensor_rate_hz");
  if (rate < 1.0) {
    std::ostringstream why;
    why << "must be at least 1 Hz, found " << rate;
    r.fail("sensor_rate_hz", why.str());
  }
  const double ratio = s.control_rate_hz / rate;
  if (rate > s.control_rate_hz || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    std::ostringstream why;
    why << "must divide the control rate " << s.control_rate_hz << " Hz by a whole number, found "
        << rate;
    r.fail("sensor_rate_hz", why.str());
  }
  s.realtime.sensor_period_steps = static_cast<int>(std::lround(ratio));
}

void loadRealTime(const YamlNode& root, Scenario& s) {
  const YamlNode r = root.child("realtime");
  r.allowOnly({"agent_phase", "answer_window", "stale_periods", "sensor_rate_hz", "injected_delay",
               "simulator_priority", "agent_priority", "recorder_priority", "participant_threads",
               "simulator_cpus", "agent_cpus", "recorder_cpus"});
  Scenario::RealTime& rt = s.realtime;
  rt.agent_phase = r.nonNegative("agent_phase");
  rt.answer_window = r.positive("answer_window");
  if (rt.answer_window >= 1.0) {
    r.fail("answer_window", "must be below 1 (a fraction of the control period), found " +
                                std::to_string(rt.answer_window));
  }
  if (rt.agent_phase >= rt.answer_window) {
    r.fail("agent_phase", "agents would wake at " + std::to_string(rt.agent_phase) +
                              " of the period, not before answer_window " +
                              std::to_string(rt.answer_window));
  }
  rt.stale_periods = r.integer("stale_periods");
  if (rt.stale_periods < 1) {
    r.fail("stale_periods", "must be at least 1, found " + std::to_string(rt.stale_periods));
  }
  loadSensorRate(r, s);
  const YamlNode delay = r.child("injected_delay");
  delay.allowOnly({"mean_s", "amplitude_s", "period_range_s", "seed"});
  rt.injected_delay = delaySpec(delay);
  if (rt.injected_delay.mean_s + rt.injected_delay.amplitude_s > 10.0) {
    // The agents hold every sample in flight: up to 10 s of them at the control rate.
    delay.fail("mean_s", "with amplitude_s, exceeds 10 s");
  }
  loadRealTimePriorities(r, rt);
  rt.simulator_cpus = cpuList(r, "simulator_cpus");
  rt.agent_cpus = cpuList(r, "agent_cpus");
  rt.recorder_cpus = cpuList(r, "recorder_cpus");
}

}  // namespace

Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  YamlNode root = YamlNode::loadFile(path);
  for (const std::string& o : overrides) {
    const std::size_t equals = o.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw ConfigError(path + ": override '" + o + "': expected key.path=value");
    }
    root.override(o.substr(0, equals), o.substr(equals + 1));
  }
  root.allowOnly({"name", "description", "controller", "arm_file", "timing", "plant", "object",
                  "agents", "graph", "admittance", "ntsm", "trajectory", "external_force",
                  "communication_delay", "realtime"});
  Scenario s;
  s.path = path;
  s.overrides = overrides;
  s.name = root.text("name");
  s.description = root.has("description") ? root.text("description") : "";
  const std::string controller = root.text("controller");
  if (controller == "admittance_ntsm") {
    s.law = ControlLaw::kAdmittanceNtsm;
  } else if (controller == "impedance") {
    s.law = ControlLaw::kImpedance;
  } else {
    root.fail("controller", "'" + controller + "' is not one of: admittance_ntsm, impedance");
  }

  const std::filesystem::path arm_path =
      std::filesystem::path(path).parent_path() / root.text("arm_file");
  s.arm_file_path = arm_path.lexically_normal().string();
  try {
    s.arm = loadPhantomOmniArmFile(s.arm_file_path);
  } catch (const ConfigError& e) {
    root.fail("arm_file", e.what());
  }

  const YamlNode timing = root.child("timing");
  timing.allowOnly({"control_rate_hz", "physics_substeps", "duration_s"});
  s.control_rate_hz = timing.positive("control_rate_hz");
  s.physics_substeps = timing.integer("physics_substeps");
  if (s.physics_substeps < 1) {
    timing.fail("physics_substeps",
                "must be at least 1, found " + std::to_string(s.physics_substeps));
  }
  s.duration_s = timing.positive("duration_s");

  const YamlNode plant = root.child("plant");
  plant.allowOnly({"friction", "model_error", "coulomb_smoothing_rad_s"});
  s.plant_friction = plant.boolean("friction");
  s.plant_model_error = plant.boolean("model_error");
  s.coulomb_smoothing_rad_s = plant.nonNegative("coulomb_smoothing_rad_s");

  const YamlNode object = root.child("object");
  object.allowOnly({"mass_kg", "inertia_diagonal_kg_m2", "rotation_xyz_deg", "gravity_m_s2"});
  s.object.mass_kg = object.positive("mass_kg");
  const Vec3 inertia = object.vec3("inertia_diagonal_kg_m2");
  for (int k = 0; k < 3; ++k) {
    if (!(inertia(k) > 0.0)) {
      object.fail("inertia_diagonal_kg_m2[" + std::to_string(k) + "]", "must be positive");
    }
  }
  s.object.inertia_body_kg_m2 = inertia.asDiagonal();
  s.object_rotation_xyz_deg = object.vec3("rotation_xyz_deg");
  s.object.gravity_m_s2 = object.vec3("gravity_m_s2");

  loadAgents(root, s);
  loadGraph(root, s);

  const YamlNode admittance = root.child("admittance");
  admittance.allowOnly({"inertia", "damping", "stiffness"});
  s.admittance.inertia = positiveSix(admittance, "inertia");
  s.admittance.damping = positiveSix(admittance, "damping");
  s.admittance.stiffness = positiveSix(admittance, "stiffness");

  const YamlNode ntsm = root.child("ntsm");
  ntsm.allowOnly({"alpha_numerator_p", "alpha_denominator_q", "beta", "kappa", "k_s"});
  s.ntsm.alpha_numerator = ntsm.integer("alpha_numerator_p");
  s.ntsm.alpha_denominator = ntsm.integer("alpha_denominator_q");
  s.ntsm.beta = ntsm.number("beta");
  s.ntsm.kappa = ntsm.number("kappa");
  s.ntsm.switching_sharpness = ntsm.number("k_s");
  inSection(ntsm, "", [&] { validateNtsmGains(s.ntsm); });

  loadTrajectory(root, s);
  loadForces(root, s);
  loadDelay(root, s);
  if (s.law == ControlLaw::kImpedance) {
    for (std::size_t i = 0; i < s.agents.size(); ++i) {
      bool has_neighbour = false;
      for (double a : s.adjacency[i]) {
        has_neighbour = has_neighbour || a != 0.0;
      }
      if (s.leader[i] <= 0.0 || has_neighbour) {
        root.fail("graph",
                  "the impedance controller tracks the leader directly: every agent needs "
                  "leader weight > 0 and no neighbours (agent " +
                      std::to_string(i) + " does not)");
      }
    }
  }
  loadRealTime(root, s);
  checkWorkspace(root, s);
  return s;
}

AgentControllerConfig agentControllerConfig(const Scenario& s, std::size_t agent) {
  AgentControllerConfig c;
  c.agent_index = agent;
  c.law = s.law;
  c.admittance = s.admittance;
  c.ntsm = s.ntsm;
  for (const ScenarioAgent& a : s.agents) {
    c.grasps.push_back(a.grasp);
  }
  c.base_frame = s.agents[agent].base_frame;
  c.object = s.object;
  return c;
}

namespace {

void emitVec(YAML::Emitter& out, const char* key, const Eigen::VectorXd& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    out << v(k);
  }
  out << YAML::EndSeq;
}

void emitDelaySpec(YAML::Emitter& out, const DelaySpec& d) {
  out << YAML::Key << "mean_s" << YAML::Value << d.mean_s;
  out << YAML::Key << "amplitude_s" << YAML::Value << d.amplitude_s;
  out << YAML::Key << "period_range_s" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << d.min_period_s << d.max_period_s << YAML::EndSeq;
  out << YAML::Key << "seed" << YAML::Value << d.seed;
}

}  // namespace

std::string effectiveScenarioYaml(const Scenario& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::Comment("Effective configuration of this run: the scenario " + s.path +
                       " with its arm file resolved.");
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "description" << YAML::Value << s.description;
  out << YAML::Key << "controller" << YAML::Value << s.controllerName();
  out << YAML::Key << "overrides" << YAML::Value << YAML::Flow << s.overrides;
  out << YAML::Key << "arm_file" << YAML::Value << s.arm_file_path;
  out << YAML::Key << "arm" << YAML::Value << YAML::BeginMap;
  const PhantomOmniParameters& p = s.arm.parameters;
  const std::pair<const char*, double> arm_values[] = {
      {"l1_m", p.l1_m},
      {"l2_m", p.l2_m},
      {"l3_m", p.l3_m},
      {"l5_m", p.l5_m},
      {"l6_m", p.l6_m},
      {"mass_a_kg", p.mass_a_kg},
      {"mass_c_kg", p.mass_c_kg},
      {"mass_be_kg", p.mass_be_kg},
      {"mass_df_kg", p.mass_df_kg},
      {"inertia_a_xx", p.inertia_a_xx},
      {"inertia_a_yy", p.inertia_a_yy},
      {"inertia_a_zz", p.inertia_a_zz},
      {"inertia_c_xx", p.inertia_c_xx},
      {"inertia_c_yy", p.inertia_c_yy},
      {"inertia_c_zz", p.inertia_c_zz},
      {"inertia_be_xx", p.inertia_be_xx},
      {"inertia_be_yy", p.inertia_be_yy},
      {"inertia_be_zz", p.inertia_be_zz},
      {"inertia_df_xx", p.inertia_df_xx},
      {"inertia_df_yy", p.inertia_df_yy},
      {"inertia_df_zz", p.inertia_df_zz},
      {"inertia_base_yy", p.inertia_base_yy},
      {"gravity_m_s2", p.gravity_m_s2},
      {"min_jacobian_determinant_m3", p.min_jacobian_determinant_m3},
      {"plant_model_error_scale", s.arm.plant_model_error_scale},
      {"elbow_relative_min_rad", s.arm.elbow_relative_min_rad},
      {"elbow_relative_max_rad", s.arm.elbow_relative_max_rad}};
  for (const auto& [key, value] : arm_values) {
    out << YAML::Key << key << YAML::Value << value;
  }
  emitVec(out, "viscous_n_m_s_rad", s.arm.friction.viscous_n_m_s_rad);
  emitVec(out, "coulomb_n_m", s.arm.friction.coulomb_n_m);
  emitVec(out, "torque_limits_n_m", s.arm.torque_limits.max_abs_n_m);
  out << YAML::EndMap;

  out << YAML::Key << "timing" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "control_rate_hz" << YAML::Value << s.control_rate_hz;
  out << YAML::Key << "physics_substeps" << YAML::Value << s.physics_substeps;
  out << YAML::Key << "duration_s" << YAML::Value << s.duration_s << YAML::EndMap;
  out << YAML::Key << "plant" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "friction" << YAML::Value << s.plant_friction;
  out << YAML::Key << "model_error" << YAML::Value << s.plant_model_error;
  out << YAML::Key << "coulomb_smoothing_rad_s" << YAML::Value << s.coulomb_smoothing_rad_s
      << YAML::EndMap;
  out << YAML::Key << "object" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "mass_kg" << YAML::Value << s.object.mass_kg;
  emitVec(out, "inertia_diagonal_kg_m2", s.object.inertia_body_kg_m2.diagonal());
  emitVec(out, "rotation_xyz_deg", s.object_rotation_xyz_deg);
  emitVec(out, "gravity_m_s2", s.object.gravity_m_s2);
  out << YAML::EndMap;
  out << YAML::Key << "agents" << YAML::Value << YAML::BeginSeq;
  for (const ScenarioAgent& a : s.agents) {
    out << YAML::BeginMap;
    emitVec(out, "base_position_m", a.base_position_m);
    emitVec(out, "base_rotation_xyz_rad", a.base_rotation_xyz_rad);
    emitVec(out, "grasp_offset_m", a.grasp_offset_m);
    emitVec(out, "grasp_rotation_xyz_rad", a.grasp_rotation_xyz_rad);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "graph" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "leader" << YAML::Value << YAML::Flow << s.leader;
  out << YAML::Key << "adjacency" << YAML::Value << YAML::BeginSeq;
  for (const auto& row : s.adjacency) {
    out << YAML::Flow << row;
  }
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "admittance" << YAML::Value << YAML::BeginMap;
  emitVec(out, "inertia", s.admittance.inertia);
  emitVec(out, "damping", s.admittance.damping);
  emitVec(out, "stiffness", s.admittance.stiffness);
  out << YAML::EndMap;
  out << YAML::Key << "ntsm" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "alpha_numerator_p" << YAML::Value << s.ntsm.alpha_numerator;
  out << YAML::Key << "alpha_denominator_q" << YAML::Value << s.ntsm.alpha_denominator;
  out << YAML::Key << "beta" << YAML::Value << s.ntsm.beta;
  out << YAML::Key << "kappa" << YAML::Value << s.ntsm.kappa;
  out << YAML::Key << "k_s" << YAML::Value << s.ntsm.switching_sharpness << YAML::EndMap;
  out << YAML::Key << "trajectory" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "waypoints_m" << YAML::Value << YAML::BeginSeq;
  for (const Vec3& w : s.trajectory.waypoints_m) {
    out << YAML::Flow << YAML::BeginSeq << w.x() << w.y() << w.z() << YAML::EndSeq;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "max_speed_m_s" << YAML::Value << s.trajectory.max_speed_m_s;
  out << YAML::Key << "max_acceleration_m_s2" << YAML::Value << s.trajectory.max_acceleration_m_s2;
  out << YAML::Key << "initial_hold_s" << YAML::Value << s.trajectory.initial_hold_s;
  out << YAML::Key << "waypoint_hold_s" << YAML::Value << s.trajectory.waypoint_hold_s;
  out << YAML::Key << "return_to_start" << YAML::Value << s.trajectory.return_to_start;
  out << YAML::Key << "final_hold_s" << YAML::Value << s.trajectory.final_hold_s << YAML::EndMap;
  out << YAML::Key << "external_force" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "sensing" << YAML::Value << "grasp_share";
  out << YAML::Key << "settle_window_s" << YAML::Value << s.settle_window_s;
  out << YAML::Key << "pulses" << YAML::Value << YAML::BeginSeq;
  for (const ForcePulse& pulse : s.pulses) {
    out << YAML::BeginMap;
    out << YAML::Key << "start_s" << YAML::Value << pulse.start_s;
    out << YAML::Key << "duration_s" << YAML::Value << pulse.duration_s;
    out << YAML::Key << "ramp_s" << YAML::Value << pulse.ramp_s;
    emitVec(out, "force_n", pulse.force_n);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "communication_delay" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "enabled" << YAML::Value << s.delay_enabled;
  emitDelaySpec(out, s.delay);
  out << YAML::EndMap;
  const Scenario::RealTime& rt = s.realtime;
  out << YAML::Key << "realtime" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "agent_phase" << YAML::Value << rt.agent_phase;
  out << YAML::Key << "answer_window" << YAML::Value << rt.answer_window;
  out << YAML::Key << "stale_periods" << YAML::Value << rt.stale_periods;
  out << YAML::Key << "sensor_rate_hz" << YAML::Value << s.control_rate_hz / rt.sensor_period_steps;
  out << YAML::Key << "injected_delay" << YAML::Value << YAML::BeginMap;
  emitDelaySpec(out, rt.injected_delay);
  out << YAML::EndMap;
  out << YAML::Key << "simulator_priority" << YAML::Value << rt.simulator_priority;
  out << YAML::Key << "agent_priority" << YAML::Value << rt.agent_priority;
  out << YAML::Key << "recorder_priority" << YAML::Value << rt.recorder_priority;
  out << YAML::Key << "participant_threads" << YAML::Value
      << (rt.participant_threads == Scenario::RealTime::ThreadPriority::kInherit ? "inherit"
                                                                                 : "set_after");
  for (const auto& [key, cpus] :
       {std::pair<const char*, const std::vector<int>*>{"simulator_cpus", &rt.simulator_cpus},
        {"agent_cpus", &rt.agent_cpus},
        {"recorder_cpus", &rt.recorder_cpus}}) {
    out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int c : *cpus) {
      out << c;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace coop
