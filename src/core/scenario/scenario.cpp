#include "coop/core/scenario/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/math/quaternion.hpp"
#include "coop/core/scenario/schema.hpp"
#include "coop/core/scenario/yaml_reader.hpp"

namespace coop {
namespace {

using schema::closed;
using schema::Field;
using schema::positiveUpTo;
using schema::symmetric;
using RealTime = Scenario::RealTime;

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kTurn = 2 * M_PI;

// ---- the tables ----------------------------------------------------------------------------
// Ranges refuse what no desktop carry can mean (1e308, 1e9 Hz) while leaving orders of
// magnitude around the paper's values (docs/model.md); each says why in its row.

constexpr const char* kWithinReach = "a desktop cell: bases and waypoints within 10 m";
constexpr const char* kAngle = "one turn either way";
constexpr const char* kHold = "a hold within the longest run (3600 s)";
constexpr const char* kWeight = "graph weights scale consensus errors; the paper's are 0 or 1";
constexpr const char* kSensing[] = {"grasp_share", nullptr};
constexpr const char* kThreads[] = {"inherit", "set_after", nullptr};

#define AT(member) COOP_SCHEMA_AT(Scenario, member)

const Field<Scenario> kRoot[] = {
    {"name", "", {}, AT(name)},
    {"description", "", {}, AT(description), nullptr, true},
    // The words and their order are the control-law table's (control_law.hpp).
    {"controller",
     "",
     {},
     schema::EnumRef<Scenario>{[](Scenario& s) { return controlLawIndex(s.law); },
                               [](Scenario& s, int k) { s.law = controlLawAt(k); }},
     controlLawNames()},
    // The words are the arm-kind table's (arm_kind.hpp), a kind a test adds among them.
    {"arm_kind", "", {}, AT(arm_kind), armKindNames(), true},
};

const Field<Scenario> kTiming[] = {
    {"control_rate_hz", "Hz",
     closed(1.0, 1e5, "the Omni's servo loop is 1 kHz; no haptic loop runs at 100 kHz"),
     AT(control_rate_hz)},
    {"physics_substeps", "",
     closed(1, 1000, "RK4 steps per period; 2 already meet the step-halving check"),
     AT(physics_substeps)},
    {"duration_s", "s", positiveUpTo(3600.0, "an hour; the paper's runs last 35 s"),
     AT(duration_s)},
};

const Field<Scenario> kPlant[] = {
    {"friction", "", {}, AT(plant_friction)},
    {"model_error", "", {}, AT(plant_model_error)},
    {"coulomb_smoothing_rad_s", "rad/s",
     closed(0.0, 10.0, "0 is the exact sign; at 10 rad/s tanh is viscous over the Omni's speeds"),
     AT(coulomb_smoothing_rad_s)},
};

const Field<Scenario> kObject[] = {
    {"mass_kg", "kg", positiveUpTo(100.0, "the paper's is 0.1 kg; three Omnis lift about 1 kg"),
     AT(object.mass_kg)},
    {"inertia_diagonal_kg_m2", "kg m^2",
     positiveUpTo(10.0, "the paper's disc is 6e-5 kg m^2; 10 is a 100 kg body 0.6 m across"),
     AT(object_inertia_diagonal_kg_m2)},
    {"rotation_xyz_deg", "deg", symmetric(360.0, kAngle), AT(object_rotation_xyz_deg)},
    {"gravity_m_s2", "m/s^2", symmetric(100.0, "0 (weightless) to about ten times Earth's"),
     AT(object.gravity_m_s2)},
};

#undef AT
#define AT(member) COOP_SCHEMA_AT(ScenarioAgent, member)

const Field<ScenarioAgent> kAgent[] = {
    {"base_position_m", "m", symmetric(10.0, kWithinReach), AT(base_position_m)},
    {"base_rotation_xyz_rad", "rad", symmetric(kTurn, kAngle), AT(base_rotation_xyz_rad)},
    {"grasp_offset_m", "m",
     symmetric(1.0, "the grasp on the object: desktop arms reach about 0.3 m"), AT(grasp_offset_m)},
    {"grasp_rotation_xyz_rad", "rad", symmetric(kTurn, kAngle), AT(grasp_rotation_xyz_rad)},
};

#undef AT
#define AT(member) COOP_SCHEMA_AT(Scenario, member)

const Field<Scenario> kGraph[] = {
    {"leader", "", closed(0.0, 1000.0, kWeight), AT(leader)},
    {"adjacency", "", closed(0.0, 1000.0, kWeight), AT(adjacency)},
};

// The paper's M_d = 0.5, D_d = 15.5, K_d = 60 (section IV.A): three orders of magnitude above.
constexpr const char* kAdmittanceWhy = "three orders of magnitude above the paper's";
const Field<Scenario> kAdmittance[] = {
    {"inertia", "kg and kg m^2", positiveUpTo(1e3, kAdmittanceWhy), AT(admittance.inertia)},
    {"damping", "N s/m and N m s/rad", positiveUpTo(1e4, kAdmittanceWhy), AT(admittance.damping)},
    {"stiffness", "N/m and N m/rad", positiveUpTo(1e5, kAdmittanceWhy), AT(admittance.stiffness)},
};

// alpha = p / q with p, q adjacent odd numbers (checked after the table).
const Field<Scenario> kNtsm[] = {
    {"alpha_numerator_p", "", closed(1, 99, "alpha = p/q in (1, 2): small odd numbers"),
     AT(ntsm.alpha_numerator)},
    {"alpha_denominator_q", "", closed(1, 99, "alpha = p/q in (1, 2): small odd numbers"),
     AT(ntsm.alpha_denominator)},
    {"beta", "", positiveUpTo(1e3, "the paper's is 1"), AT(ntsm.beta)},
    {"kappa", "m/s^2", positiveUpTo(1e4, "the paper's is 10"), AT(ntsm.kappa)},
    {"k_s", "1/m", positiveUpTo(1e6, "the paper's is 200"), AT(ntsm.switching_sharpness)},
};

const Field<Scenario> kTrajectory[] = {
    {"waypoints_m", "m", symmetric(10.0, kWithinReach), AT(trajectory.waypoints_m)},
    {"max_speed_m_s", "m/s", positiveUpTo(10.0, "the paper's legs run at 15 mm/s"),
     AT(trajectory.max_speed_m_s)},
    {"max_acceleration_m_s2", "m/s^2", positiveUpTo(100.0, "the paper's ramps are 15 mm/s^2"),
     AT(trajectory.max_acceleration_m_s2)},
    {"initial_hold_s", "s", closed(0.0, 3600.0, kHold), AT(trajectory.initial_hold_s)},
    {"waypoint_hold_s", "s", closed(0.0, 3600.0, kHold), AT(trajectory.waypoint_hold_s)},
    {"return_to_start", "", {}, AT(trajectory.return_to_start)},
    {"final_hold_s", "s", closed(0.0, 3600.0, kHold), AT(trajectory.final_hold_s)},
};

const Field<Scenario> kExternalForce[] = {
    {"sensing", "", {}, AT(force_sensing), kSensing},
    {"settle_window_s", "s", positiveUpTo(3600.0, kHold), AT(settle_window_s)},
};

const Field<Scenario> kDelayEnabled[] = {
    {"enabled", "", {}, AT(delay_enabled)},
};

#undef AT
#define AT(member) COOP_SCHEMA_AT(ForcePulse, member)

const Field<ForcePulse> kPulse[] = {
    {"start_s", "s", closed(0.0, 3600.0, kHold), AT(start_s)},
    {"duration_s", "s", positiveUpTo(3600.0, kHold), AT(duration_s)},
    {"ramp_s", "s", closed(0.0, 1800.0, "at most half of the longest pulse"), AT(ramp_s)},
    {"force_n", "N", symmetric(100.0, "the paper's pulses are 1 N; Omnis resist a few N"),
     AT(force_n)},
};

#undef AT
#define AT(member) COOP_SCHEMA_AT(DelaySpec, member)

const Field<DelaySpec> kDelay[] = {
    {"mean_s", "s", closed(0.0, 10.0, "the paper's delays are 0.1 s; 10 s is no carry"),
     AT(mean_s)},
    {"amplitude_s", "s", closed(0.0, 10.0, "at most the mean (checked after the table)"),
     AT(amplitude_s)},
    {"period_range_s", "s", positiveUpTo(3600.0, "the delay's variation within the longest run"),
     [](DelaySpec& d) {
       return schema::Interval{&d.min_period_s, &d.max_period_s};
     }},
    {"seed", "", closed(0.0, 9007199254740992.0, "any integer a double holds exactly"), AT(seed)},
};

#undef AT
#define AT(member) COOP_SCHEMA_AT(RealTime, member)

constexpr const char* kPriority = "SCHED_FIFO priorities";
constexpr const char* kCpu = "CPU numbers of Linux's default CONFIG_NR_CPUS range";
const Field<RealTime> kRealTime[] = {
    {"agent_phase",
     "period",
     {0.0, 1.0, false, true, "a fraction of the control period"},
     AT(agent_phase)},
    {"answer_window",
     "period",
     {0.0, 1.0, true, true, "a fraction of the control period"},
     AT(answer_window)},
    {"stale_periods", "", closed(1, 1000, "an input a second old at 1 kHz is stale"),
     AT(stale_periods)},
    {"agent_lost_after_s", "s",
     positiveUpTo(60.0, "a minute of silence is a lost agent at any rate"), AT(agent_lost_after_s),
     nullptr, true},
    {"liveliness_lease_s", "s",
     positiveUpTo(60.0, "longer than the step timeout a lease finds nothing silence would not"),
     AT(liveliness_lease_s), nullptr, true},
    {"liveliness_assert_period_s", "s",
     positiveUpTo(60.0, "shorter than liveliness_lease_s (checked after)"),
     AT(liveliness_assert_period_s), nullptr, true},
    {"sensor_rate_hz", "Hz", closed(1.0, 1e5, "at most the control rate (checked after)"),
     AT(sensor_rate_hz)},
};

// The host settings of the same section: how urgently and where each node's threads run on its
// machine. Nodes on different hosts may set them differently and still run one scenario, so
// the digest leaves them out (canonicalYaml).
const Field<RealTime> kRealTimeHost[] = {
    {"simulator_priority", "", closed(1, 99, kPriority), AT(simulator_priority)},
    {"agent_priority", "", closed(1, 99, kPriority), AT(agent_priority)},
    {"recorder_priority", "", closed(1, 99, kPriority), AT(recorder_priority)},
    {"participant_threads", "", {}, COOP_SCHEMA_ENUM(RealTime, participant_threads), kThreads},
    {"simulator_cpus", "", closed(0, 1023, kCpu), AT(simulator_cpus)},
    {"agent_cpus", "", closed(0, 1023, kCpu), AT(agent_cpus)},
    {"recorder_cpus", "", closed(0, 1023, kCpu), AT(recorder_cpus)},
};

#undef AT

// One entry of faults.lost_agents, as the file has it (the agent numbered from 1).
struct LostAgentRow {
  int agent = 0;
  double time_s = 0.0;
  AgentFault::Variant variant = AgentFault::Variant::kHold;
  double detection_delay_s = 0.0;
  double rejoin_after_s = 0.0;
  double rejoin_ramp_s = 0.5;
};

#define AT(member) COOP_SCHEMA_AT(LostAgentRow, member)

constexpr const char* kVariants[] = {"hold", "release", nullptr};
const Field<LostAgentRow> kLostAgent[] = {
    {"agent", "",
     closed(1, kMaxAgents, "an agent of the scenario, numbered from 1 (checked after)"), AT(agent)},
    {"time_s", "s", closed(0.0, 3600.0, "within the run (checked after)"), AT(time_s)},
    {"variant", "", {}, COOP_SCHEMA_ENUM(LostAgentRow, variant), kVariants},
    {"detection_delay_s", "s", closed(0.0, 60.0, "in process only; over DDS it is measured"),
     AT(detection_delay_s), nullptr, true},
    {"rejoin_after_s", "s", closed(0.0, 3600.0, "within the longest run; 0: stays lost"),
     AT(rejoin_after_s), nullptr, true},
    {"rejoin_ramp_s", "s", closed(0.0, 60.0, "a share taken back over at most a minute"),
     AT(rejoin_ramp_s), nullptr, true},
};

#undef AT

const Field<RunFaults> kFaults[] = {
    {"orphan_hears_leader",
     "",
     {},
     COOP_SCHEMA_AT(RunFaults, rule.orphan_hears_leader),
     nullptr,
     true},
};

Quat fromXyzAngles(const Vec3& angles_rad) {
  return quaternionFromZyx(angles_rad.z(), angles_rad.y(), angles_rad.x());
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

std::string readable(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", v);
  return buffer;
}

// ---- checks across rows --------------------------------------------------------------------

void loadAgents(const YamlNode& root, Scenario& s) {
  const YamlNode list = root.child("agents");
  const std::size_t n = list.sequenceSize();
  if (n == 0 || n > kMaxAgents) {
    root.fail("agents", "expected 1 to " + std::to_string(kMaxAgents) + " agents, found " +
                            std::to_string(n));
  }
  for (std::size_t i = 0; i < n; ++i) {
    ScenarioAgent agent;
    schema::readSection(list.element(i), kAgent, agent);
    agent.base_frame =
        FrameTransform(fromXyzAngles(agent.base_rotation_xyz_rad), agent.base_position_m);
    agent.grasp.offset_object_m = agent.grasp_offset_m;
    agent.grasp.relative_orientation = fromXyzAngles(agent.grasp_rotation_xyz_rad);
    s.agents.push_back(agent);
  }
}

void checkGraph(const YamlNode& root, const Scenario& s) {
  const YamlNode graph = root.child("graph");
  if (s.leader.size() != s.agents.size()) {
    graph.fail("leader", "has " + std::to_string(s.leader.size()) + " entries for " +
                             std::to_string(s.agents.size()) + " agents");
  }
  inSection(graph, "", [&] { CommunicationGraph check(s.adjacency, s.leader); });
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const bool has_neighbour = std::any_of(s.adjacency[i].begin(), s.adjacency[i].end(),
                                           [](double a) { return a != 0.0; });
    const std::string problem = controlLawGraphProblem(s.law, s.leader[i], has_neighbour);
    if (!problem.empty()) {
      root.fail("graph", problem + " (agent " + std::to_string(i) + " has not)");
    }
  }
}

void loadForces(const YamlNode& root, Scenario& s) {
  const YamlNode f = root.child("external_force");
  schema::readSection(f, kExternalForce, s, {"pulses"});
  const YamlNode pulses = f.child("pulses");
  for (std::size_t k = 0; k < pulses.sequenceSize(); ++k) {
    const YamlNode p = pulses.element(k);
    ForcePulse pulse;
    schema::readSection(p, kPulse, pulse);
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

// A delay block's rows, then what ties them: the delay stays positive, samples keep their
// order, and a delay line holds every sample in flight.
DelaySpec loadDelaySpec(const YamlNode& d, const Scenario& s,
                        std::initializer_list<const char*> also) {
  DelaySpec spec;
  schema::readSection(d, kDelay, spec, also);
  if (spec.amplitude_s > spec.mean_s) {
    d.fail("amplitude_s", "exceeds mean_s: the delay would become negative");
  }
  // Samples keep their order only while the delay changes slower than time itself.
  if (2 * M_PI * spec.amplitude_s / spec.min_period_s >= 1.0) {
    d.fail("amplitude_s", "varies too fast for period_range_s (2 pi amplitude / min period >= 1)");
  }
  const double in_flight = (spec.mean_s + spec.amplitude_s) * s.control_rate_hz;
  if (in_flight > 1e5) {
    d.fail("mean_s", "with amplitude_s, keeps " + readable(in_flight) +
                         " samples in flight at the control rate; at most 1e+05 (memory)");
  }
  return spec;
}

void checkWaypoint(const YamlNode& root, const Scenario& s, std::size_t k, std::size_t i) {
  const Vec3 grasp_world =
      s.trajectory.waypoints_m[k] + s.trajectory.orientation * s.agents[i].grasp_offset_m;
  const Vec3 local = s.agents[i].base_frame.pointToFrame(grasp_world);
  const std::string problem = s.armKind().workspace_problem(s, i, local);
  if (!problem.empty()) {
    std::ostringstream m;
    m << "outside the workspace: agent " << i << " would hold its grasp at (" << local.x() << ", "
      << local.y() << ", " << local.z() << ") m in its frame, " << problem;
    root.child("trajectory").child("waypoints_m").fail("[" + std::to_string(k) + "]", m.str());
  }
}

void checkWorkspace(const YamlNode& root, const Scenario& s) {
  for (std::size_t k = 0; k < s.trajectory.waypoints_m.size(); ++k) {
    for (std::size_t i = 0; i < s.agents.size(); ++i) {
      checkWaypoint(root, s, k, i);
    }
  }
}

void checkTiming(const YamlNode& root, const Scenario& s) {
  const double steps = std::round(s.duration_s * s.control_rate_hz);
  if (steps < 1.0 || steps > kMaxRunSteps) {
    root.child("timing").fail("duration_s", "with control_rate_hz " + readable(s.control_rate_hz) +
                                                " gives " + readable(steps) +
                                                " steps; a run has 1 to " + readable(kMaxRunSteps));
  }
}

// The sensor topics (state, external wrench) at the control rate or an integer fraction of it.
void checkSensorRate(const YamlNode& r, Scenario& s) {
  const double rate = s.realtime.sensor_rate_hz;
  const double ratio = s.control_rate_hz / rate;
  if (rate > s.control_rate_hz || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio) {
    r.fail("sensor_rate_hz", "must divide the control rate " + readable(s.control_rate_hz) +
                                 " Hz by a whole number, found " + readable(rate));
  }
  s.realtime.sensor_period_steps = static_cast<int>(std::lround(ratio));
}

void loadRealTime(const YamlNode& root, Scenario& s) {
  const YamlNode r = root.child("realtime");
  RealTime& rt = s.realtime;
  std::vector<std::string> keys = schema::keysOf(kRealTime, {"injected_delay"});
  const std::vector<std::string> host_keys = schema::keysOf(kRealTimeHost);
  keys.insert(keys.end(), host_keys.begin(), host_keys.end());
  r.allowOnly(keys);
  schema::readFields(r, kRealTime, rt);
  schema::readFields(r, kRealTimeHost, rt);
  if (rt.agent_phase >= rt.answer_window) {
    r.fail("agent_phase", "agents would wake at " + readable(rt.agent_phase) +
                              " of the period, not before answer_window " +
                              readable(rt.answer_window));
  }
  if (rt.recorder_priority >= std::min(rt.agent_priority, rt.simulator_priority)) {
    r.fail("recorder_priority", "must be below the control path's priorities (simulator " +
                                    std::to_string(rt.simulator_priority) + ", agents " +
                                    std::to_string(rt.agent_priority) + "), found " +
                                    std::to_string(rt.recorder_priority));
  }
  if (rt.liveliness_assert_period_s >= rt.liveliness_lease_s) {
    // An assertion per lease at most: one late message would lapse it.
    r.fail("liveliness_assert_period_s", "must be shorter than liveliness_lease_s " +
                                             readable(rt.liveliness_lease_s) + " s, found " +
                                             readable(rt.liveliness_assert_period_s));
  }
  checkSensorRate(r, s);
  const YamlNode delay = r.child("injected_delay");
  rt.injected_delay = loadDelaySpec(delay, s, {});
  if (rt.injected_delay.mean_s + rt.injected_delay.amplitude_s > 10.0) {
    // The agents hold every sample in flight: up to 10 s of them at the control rate.
    delay.fail("mean_s", "with amplitude_s, exceeds 10 s");
  }
}

// The optional `faults:` section: its rows, then validateFaults across them and the run.
void loadFaults(const YamlNode& root, Scenario& s) {
  if (!root.has("faults")) {
    return;
  }
  const YamlNode f = root.child("faults");
  schema::readSection(f, kFaults, s.faults, {"lost_agents"});
  const YamlNode list = f.child("lost_agents");
  for (std::size_t k = 0; k < list.sequenceSize(); ++k) {
    LostAgentRow row;
    schema::readSection(list.element(k), kLostAgent, row);
    s.faults.lost_agents.push_back({static_cast<std::size_t>(row.agent - 1), row.time_s,
                                    row.variant, row.detection_delay_s, row.rejoin_after_s,
                                    row.rejoin_ramp_s});
  }
  validateFaults(s.faults, s);
}

// The arm: `arm_file` (relative to the scenario file) or an inline `arm:`; the `arm.`
// overrides of an arm file edit its tree.
void loadArm(const YamlNode& root, Scenario& s, const std::vector<std::string>& arm_overrides) {
  if (root.has("arm_file") == root.has("arm")) {
    root.fail("arm_file", "expected either arm_file (a path) or an inline arm: mapping");
  }
  if (root.has("arm")) {
    s.arm = readPhantomOmniArm(root.child("arm"));
    return;
  }
  const std::filesystem::path arm_path =
      std::filesystem::path(root.file()).parent_path() / root.text("arm_file");
  s.arm_file_path = arm_path.lexically_normal().string();
  try {
    YamlNode file = YamlNode::loadFile(s.arm_file_path);
    for (const std::string& o : arm_overrides) {
      const std::size_t equals = o.find('=');
      file.override(o.substr(4, equals - 4), o.substr(equals + 1));  // without "arm."
    }
    s.arm = readPhantomOmniArm(file);
  } catch (const ConfigError& e) {
    root.fail("arm_file", e.what());
  }
}

// Applies the overrides to the file's tree; returns those of an arm file's (`arm.` keys when
// the arm is not inline), applied once the file is found. Each edits a key the file has, and
// the tables then check the value as any other.
std::vector<std::string> applyOverrides(YamlNode& root, const std::vector<std::string>& overrides) {
  std::vector<std::string> arm;
  for (const std::string& o : overrides) {
    const std::size_t equals = o.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw ConfigError(root.file() + ": override '" + o + "': expected key.path=value");
    }
    if (o.rfind("arm.", 0) == 0 && !root.has("arm")) {
      arm.push_back(o);
    } else {
      root.override(o.substr(0, equals), o.substr(equals + 1));
    }
  }
  return arm;
}

// `base` with `top` laid over it: a mapping into a mapping, key by key; anything else replaces.
void layOver(YAML::Node base, const YAML::Node& top, const std::string& file) {
  for (const auto& entry : top) {
    if (!entry.first.IsScalar()) {
      throw ConfigError(file + ": a key must be a plain word, found a complex key");
    }
    const std::string key = entry.first.as<std::string>();
    YAML::Node below = base[key];
    if (entry.second.IsMap() && below.IsMap()) {
      layOver(below, entry.second, file);
    } else {
      base[key] = YAML::Clone(entry.second);
    }
  }
}

// The file's tree; with `extends: PATH` (relative to the file) the tree of that scenario with
// this file's keys laid over it, so a variant names only what it changes. An `arm_file` that
// comes from the base stays the base's file.
YamlNode loadScenarioTree(const std::string& path, int depth = 0) {
  YamlNode top = YamlNode::loadFile(path);
  if (!top.has("extends")) {
    return top;
  }
  if (depth >= 8) {
    top.fail("extends", "more than 8 scenarios extend each other (a cycle?)");
  }
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const std::string base_path = (dir / top.text("extends")).lexically_normal().string();
  YamlNode base = [&] {
    try {
      return loadScenarioTree(base_path, depth + 1);
    } catch (const ConfigError& e) {
      top.fail("extends", e.what());
    }
  }();
  YAML::Node tree = YAML::Clone(base.raw());
  if (tree["arm_file"] && !top.has("arm_file") && !top.has("arm")) {
    const std::filesystem::path arm =
        std::filesystem::path(base_path).parent_path() / tree["arm_file"].as<std::string>();
    tree["arm_file"] = arm.lexically_normal().lexically_relative(dir.empty() ? "." : dir).string();
  }
  YAML::Node own = YAML::Clone(top.raw());
  own.remove("extends");
  layOver(tree, own, path);
  return YamlNode(tree, path, "");
}

// Every section through its table, in the file's order; then the values derived from them.
void readTables(const YamlNode& root, Scenario& s) {
  schema::readSection(
      root, kRoot, s,
      {"arm_file", "arm", "timing", "plant", "object", "agents", "graph", "admittance", "ntsm",
       "trajectory", "external_force", "communication_delay", "realtime", "faults"});
  schema::readSection(root.child("timing"), kTiming, s);
  schema::readSection(root.child("plant"), kPlant, s);
  schema::readSection(root.child("object"), kObject, s);
  s.object.inertia_body_kg_m2 = s.object_inertia_diagonal_kg_m2.asDiagonal();
  loadAgents(root, s);
  schema::readSection(root.child("graph"), kGraph, s);
  schema::readSection(root.child("admittance"), kAdmittance, s);
  const YamlNode ntsm = root.child("ntsm");
  schema::readSection(ntsm, kNtsm, s);
  inSection(ntsm, "", [&] { validateNtsmGains(s.ntsm); });
  const YamlNode trajectory = root.child("trajectory");
  schema::readSection(trajectory, kTrajectory, s);
  s.trajectory.orientation = fromXyzAngles(s.object_rotation_xyz_deg * kDegToRad);
  inSection(trajectory, "", [&] { WaypointTrajectory check(s.trajectory); });
  loadForces(root, s);
  const YamlNode delay = root.child("communication_delay");
  schema::readFields(delay, kDelayEnabled, s);
  s.delay = loadDelaySpec(delay, s, {"enabled"});
}

}  // namespace

Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  YamlNode root = loadScenarioTree(path);
  const std::vector<std::string> arm_overrides = applyOverrides(root, overrides);
  Scenario s;
  s.path = path;
  s.overrides = overrides;
  readTables(root, s);
  checkTiming(root, s);
  loadArm(root, s, arm_overrides);
  checkGraph(root, s);
  loadRealTime(root, s);
  checkWorkspace(root, s);
  loadFaults(root, s);
  return s;
}

const ArmKind& Scenario::armKind() const {
  const ArmKind* kind = findArmKind(arm_kind);
  if (kind == nullptr) {
    // The loader refuses an unknown word; only a scenario edited in code gets here.
    throw std::logic_error(path + ": arm_kind: no arm kind '" + arm_kind + "' is declared");
  }
  return *kind;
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

template <class Owner, std::size_t N>
void emitMap(YAML::Emitter& out, const char* key, const Field<Owner> (&table)[N],
             const Owner& owner) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, table, owner);
  out << YAML::EndMap;
}

void emitDelay(YAML::Emitter& out, const char* key, const DelaySpec& d,
               const Scenario* enabled_of = nullptr) {
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  if (enabled_of != nullptr) {
    schema::emitFields(out, kDelayEnabled, *enabled_of);
  }
  schema::emitFields(out, kDelay, d);
  out << YAML::EndMap;
}

void emitLists(YAML::Emitter& out, const Scenario& s) {
  out << YAML::Key << "agents" << YAML::Value << YAML::BeginSeq;
  for (const ScenarioAgent& a : s.agents) {
    out << YAML::BeginMap;
    schema::emitFields(out, kAgent, a);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  emitMap(out, "graph", kGraph, s);
  emitMap(out, "admittance", kAdmittance, s);
  emitMap(out, "ntsm", kNtsm, s);
  emitMap(out, "trajectory", kTrajectory, s);
  out << YAML::Key << "external_force" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kExternalForce, s);
  out << YAML::Key << "pulses" << YAML::Value << YAML::BeginSeq;
  for (const ForcePulse& p : s.pulses) {
    out << YAML::Flow << YAML::BeginMap;
    schema::emitFields(out, kPulse, p);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

// Only a scenario with faults has the section: the others' text (and digest) is unchanged.
void emitFaults(YAML::Emitter& out, const RunFaults& faults) {
  if (faults.lost_agents.empty()) {
    return;
  }
  out << YAML::Key << "faults" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kFaults, faults);
  out << YAML::Key << "lost_agents" << YAML::Value << YAML::BeginSeq;
  for (const AgentFault& f : faults.lost_agents) {
    const LostAgentRow row{static_cast<int>(f.agent + 1), f.time_s,         f.variant,
                           f.detection_delay_s,           f.rejoin_after_s, f.rejoin_ramp_s};
    out << YAML::Flow << YAML::BeginMap;
    schema::emitFields(out, kLostAgent, row);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
}

constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

constexpr bool kWithHostSettings = true;

// The canonical text, with or without realtime's host settings (kRealTimeHost).
std::string canonicalYaml(const Scenario& s, bool with_host_settings) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  schema::emitFields(out, kRoot, s);
  out << YAML::Key << "arm" << YAML::Value;
  emitPhantomOmniArm(out, s.arm);
  emitMap(out, "timing", kTiming, s);
  emitMap(out, "plant", kPlant, s);
  emitMap(out, "object", kObject, s);
  emitLists(out, s);
  emitDelay(out, "communication_delay", s.delay, &s);
  out << YAML::Key << "realtime" << YAML::Value << YAML::BeginMap;
  schema::emitFields(out, kRealTime, s.realtime);
  if (with_host_settings) {
    schema::emitFields(out, kRealTimeHost, s.realtime);
  }
  emitDelay(out, "injected_delay", s.realtime.injected_delay);
  out << YAML::EndMap;
  emitFaults(out, s.faults);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

std::string canonicalScenarioYaml(const Scenario& s) {
  return canonicalYaml(s, kWithHostSettings);
}

std::string effectiveScenarioYaml(const Scenario& s) {
  std::string overrides;
  for (const std::string& o : s.overrides) {
    overrides += " --set " + o;
  }
  std::string head = "# Effective configuration of a run: " + s.path +
                     (overrides.empty() ? std::string(" (no overrides)") : overrides) + "\n";
  if (!s.arm_file_path.empty()) {
    head += "# The arm is inline: the values of " + s.arm_file_path + ".\n";
  }
  head += "# `coop run` on this file repeats the run. Digest " + digestText(scenarioDigest(s)) +
          " (FNV-1a of the lines below without realtime's host settings: the priorities, the\n"
          "# CPU lists and participant_threads).\n";
  return head + canonicalScenarioYaml(s);
}

std::uint64_t scenarioDigest(const Scenario& s) {
  std::uint64_t hash = kFnvOffset;
  for (const char c : canonicalYaml(s, !kWithHostSettings)) {
    hash = (hash ^ static_cast<unsigned char>(c)) * kFnvPrime;
  }
  return hash;
}

std::string digestText(std::uint64_t digest) {
  char buffer[20];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(digest));
  return buffer;
}

std::vector<schema::RowDescription> scenarioSchema() {
  std::vector<schema::RowDescription> rows;
  for (auto part :
       {schema::describe(kRoot, ""), schema::describe(kTiming, "timing."),
        schema::describe(kPlant, "plant."), schema::describe(kObject, "object."),
        schema::describe(kAgent, "agents[i]."), schema::describe(kGraph, "graph."),
        schema::describe(kAdmittance, "admittance."), schema::describe(kNtsm, "ntsm."),
        schema::describe(kTrajectory, "trajectory."),
        schema::describe(kExternalForce, "external_force."),
        schema::describe(kPulse, "external_force.pulses[k]."),
        schema::describe(kDelayEnabled, "communication_delay."),
        schema::describe(kDelay, "communication_delay."), schema::describe(kRealTime, "realtime."),
        schema::describe(kRealTimeHost, "realtime."),
        schema::describe(kDelay, "realtime.injected_delay."), schema::describe(kFaults, "faults."),
        schema::describe(kLostAgent, "faults.lost_agents[k].")}) {
    rows.insert(rows.end(), part.begin(), part.end());
  }
  return rows;
}

}  // namespace coop
