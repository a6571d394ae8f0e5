#pragma once
// A scenario file (scenarios/*.yaml): everything one run of the paper's section IV needs. The
// loader fills the parameter structs each room declares, so there is one definition of every
// parameter set and no mirror structs to keep in sync.

#include <cstdint>
#include <string>
#include <vector>

#include "coop/core/control/admittance.hpp"
#include "coop/core/control/agent_controller.hpp"
#include "coop/core/control/ntsm.hpp"
#include "coop/core/math/frames.hpp"
#include "coop/core/model/grasp.hpp"
#include "coop/core/model/object.hpp"
#include "coop/core/scenario/arm_file.hpp"
#include "coop/core/scenario/arm_kind.hpp"
#include "coop/core/scenario/faults.hpp"
#include "coop/core/sim/delay_line.hpp"
#include "coop/core/sim/force_profile.hpp"
#include "coop/core/sim/trajectory.hpp"

namespace coop {

struct ScenarioAgent {
  Vec3 base_position_m = Vec3::Zero();         // wDelta^i
  Vec3 base_rotation_xyz_rad = Vec3::Zero();   // wR^i = Rz Ry Rx, angles about x, y, z
  Vec3 grasp_offset_m = Vec3::Zero();          // r_i, object frame
  Vec3 grasp_rotation_xyz_rad = Vec3::Zero();  // delta_xi_i as angles about x, y, z
  FrameTransform base_frame;                   // derived
  GraspGeometry grasp;                         // derived
};

struct Scenario {
  std::string path;                    // the file it came from
  std::vector<std::string> overrides;  // command-line edits applied to it
  std::string name;
  std::string description;
  ControlLaw law = ControlLaw::kAdmittanceNtsm;

  /// The arm file as resolved (relative to the scenario file); empty when the scenario holds
  /// its arm inline (`arm:`, as the run folder's scenario.yaml does).
  std::string arm_file_path;
  PhantomOmniArmFile arm;
  /// The arm kind's word (arm_kind.hpp): its model, plant and controller. The Phantom Omni's
  /// constants are `arm` above.
  std::string arm_kind = "phantom_omni";

  double control_rate_hz = 0.0;
  int physics_substeps = 0;
  double duration_s = 0.0;

  bool plant_friction = true;
  bool plant_model_error = true;  // scale the plant's M, C, G by arm.plant_model_error_scale
  double coulomb_smoothing_rad_s = 0.0;

  ObjectParameters object;  // its inertia from object_inertia_diagonal_kg_m2
  Vec3 object_inertia_diagonal_kg_m2 = Vec3::Zero();
  Vec3 object_rotation_xyz_deg = Vec3::Zero();

  std::vector<ScenarioAgent> agents;
  std::vector<std::vector<double>> adjacency;
  std::vector<double> leader;

  AdmittanceGains admittance;
  NtsmGains ntsm;
  TrajectorySpec trajectory;
  std::vector<ForcePulse> pulses;
  std::string force_sensing = "grasp_share";  // how h_e reaches the agents; one way so far

  bool delay_enabled = false;
  DelaySpec delay;

  /// Seconds at the end of each force plateau over which the settled deflection is averaged.
  double settle_window_s = 0.0;

  /// The distributed runtime's real-time mode (`coop launch --mode realtime`); the in-process
  /// run and lockstep ignore it. Phases are fractions of the control period.
  struct RealTime {
    /// How a node's Fast DDS threads get its priority: created from the node's real-time
    /// thread (they inherit it), or each set after the participant exists.
    enum class ThreadPriority { kInherit, kSetAfter };
    double agent_phase = 0.0;    // agents wake this long after the simulator's period starts
    double answer_window = 0.0;  // the simulator takes commands this long after publishing
    int stale_periods = 0;       // inputs older than this trigger the safe action
    /// An agent silent this long is lost to the simulator and to the other agents, who then
    /// share its load (docs/faults_model.md); a sample from it later brings it back.
    double agent_lost_after_s = 0.05;
    /// Every node's writers assert AUTOMATIC liveliness with this lease [s], asserted every
    /// liveliness_assert_period_s, where the Fast DDS version finds a dead writer by it (3.x;
    /// docs/faults.md). Then a lapsed lease, not silence, finds a lost node, and a live node
    /// silent for a while is not lost; without it, agent_lost_after_s of silence is the rule.
    double liveliness_lease_s = 0.25;
    double liveliness_assert_period_s = 0.05;
    double sensor_rate_hz = 0.0;  // the sensor topics' rate: the control rate / a whole number
    /// The simulator publishes the sensor topics (state, external wrench) every this many
    /// control steps (from sensor_rate_hz); the agents still run every step on the newest.
    int sensor_period_steps = 1;
    /// Extra delay on the inter-agent channels, added on the receiving side in wall time (on
    /// top of any communication_delay); mean 0: none.
    DelaySpec injected_delay;
    int simulator_priority = 0;  // SCHED_FIFO, when allowed
    int agent_priority = 0;
    int recorder_priority = 0;  // below the control path: the recorder only watches
    ThreadPriority participant_threads = ThreadPriority::kInherit;
    std::vector<int> simulator_cpus;  // CPU affinity of each node's threads; empty: any CPU
    std::vector<int> agent_cpus;
    std::vector<int> recorder_cpus;
  } realtime;

  /// Agents lost mid-carry (the optional `faults:` section); none by default.
  RunFaults faults;

  double controlPeriod() const noexcept { return 1.0 / control_rate_hz; }
  /// The arm kind's row; the loader has checked the word.
  const ArmKind& armKind() const;
  /// Joints per arm: the length of every joint vector of the run (records, commands, samples).
  int jointCount() const { return armKind().joint_count; }
  std::size_t agentCount() const noexcept { return agents.size(); }
  const char* controllerName() const { return controlLawRow(law).name; }
};

/// Loads and validates a scenario through the parameter tables (scenario.cpp, arm_file.cpp):
/// throws ConfigError "<file>: <key>: <problem>" on missing keys, wrong types, a value outside
/// its row's range (named with readable bounds), alpha not a ratio of adjacent odd numbers in
/// (1, 2), a graph in which some agent is not reached from the leader, more than kMaxRunSteps
/// steps, and waypoints outside the workspace. The arm is `arm_file` (relative to the scenario
/// file) or an inline `arm:` mapping. `overrides` are "dotted.key=value" edits applied to the
/// file before it is read (see YamlNode::override), for parameter studies from the command
/// line; "arm.<key>" edits the arm file's values.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& overrides = {});

/// The configuration as the loader reads it, every number exact and the arm inline, with no
/// comments: loading it gives the same Scenario (and a run bit-identical numbers), wherever the
/// file is moved. The digest covers this text.
std::string canonicalScenarioYaml(const Scenario& scenario);

/// canonicalScenarioYaml under comments naming the source file, the command-line overrides,
/// the arm file and the digest: the run folder's scenario.yaml.
std::string effectiveScenarioYaml(const Scenario& scenario);

/// FNV-1a (64 bit) of canonicalScenarioYaml without realtime's host settings (the nodes'
/// priorities, CPU lists and participant_threads): nodes that loaded the same configuration
/// have the same digest, whatever the files were called, where they were, and however each host
/// places and ranks its nodes' threads.
std::uint64_t scenarioDigest(const Scenario& scenario);
/// The digest as 16 hexadecimal digits.
std::string digestText(std::uint64_t digest);

/// Most agents a scenario may have: the bound of the IDL's fixed arrays (idl/bounds.idl
/// MAX_AGENTS, which the runtime checks against this), so that a run over DDS carries every
/// scenario that loads.
constexpr std::size_t kMaxAgents = 24;

/// Most steps a run may have. Each step is a CSV row of 1.6 kB with three agents (2.1 kB with
/// four) and, in process, took 0.33 ms on the loaded 2-core test machine (tests/core
/// test_replay: 600 steps in 0.196 s), so 1e7 steps is 16 GB and about an hour; a longer run
/// is a typo (control_rate_hz: 1e9 gives 3.5e10 steps) rather than an experiment.
constexpr double kMaxRunSteps = 1e7;

/// Every row of the scenario's tables (key, unit, range, reason), for documentation and tests.
std::vector<schema::RowDescription> scenarioSchema();

/// Controller configuration of agent i, built from the scenario.
AgentControllerConfig agentControllerConfig(const Scenario& scenario, std::size_t agent);

}  // namespace coop
