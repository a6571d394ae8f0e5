# Case 1 of the paper (section IV.B): centralized admittance + NTSM. Every agent hears the
# leader (the desired object trajectory) and no other agent.
#
# Sources: "paper IV.A" is Wan, Pan, Chen, section IV.A; "model N" is section N of docs/model.md,
# which gives defaults for what the paper leaves open (its section 4).

name: centralized
description: Centralized admittance-based NTSM control (paper Figs. 4 and 5)
controller: admittance_ntsm          # admittance_ntsm | impedance
arm_file: arms/phantom_omni.yaml     # relative to this file

timing:
  control_rate_hz: 1000     # model 4: the Omni's servo rate
  physics_substeps: 2       # plant RK4 steps per control period (0.5 ms); docs/benchmarks.md
                            # has the step-halving accuracy check
  duration_s: 35.0          # trajectory (about 21 s) plus the last force pulse and a rest

plant:
  friction: true            # paper IV.A friction in the plant
  model_error: true         # paper IV.A: plant uses 0.8 M, 0.8 C, 0.8 G (scale in the arm file)
  # The Coulomb term's sgn(qdot) is replaced by tanh(qdot / this) so the fixed-step integrator
  # does not chatter at qdot = 0. docs/benchmarks.md reports how results move at a ten times
  # sharper value (0.001).
  coulomb_smoothing_rad_s: 0.01

object:
  mass_kg: 0.1                                   # model 4: light enough for three Omnis
  inertia_diagonal_kg_m2: [6.25e-5, 6.25e-5, 1.25e-4]  # model 4: thin disc, r = 0.05 m
  rotation_xyz_deg: [0.0, 0.0, 0.0]              # paper IV.A: xi_o = [1, 0, 0, 0]
  gravity_m_s2: [0.0, 0.0, -9.81]                # along -z of the world (model 3)

# Paper IV.A, r = 0.05 m: bases wDelta^i and wR^i (angles about x, y, z; R = Rz Ry Rx) and grasp
# offsets r_i on the object. The tips turn freely about the grasps: identity grasp rotation.
agents:
  - base_position_m: [0.0, -0.1, 0.0]
    base_rotation_xyz_rad: [0.0, 0.0, 0.0]
    grasp_offset_m: [0.0, -0.05, 0.0]
    grasp_rotation_xyz_rad: [0.0, 0.0, 0.0]
  - base_position_m: [0.08660254037844387, 0.05, 0.0]
    base_rotation_xyz_rad: [0.0, 0.0, -2.0943951023931953]
    grasp_offset_m: [0.04330127018922193, 0.025, 0.0]
    grasp_rotation_xyz_rad: [0.0, 0.0, 0.0]
  - base_position_m: [-0.08660254037844387, 0.05, 0.0]
    base_rotation_xyz_rad: [0.0, 0.0, 2.0943951023931953]
    grasp_offset_m: [-0.04330127018922193, 0.025, 0.0]
    grasp_rotation_xyz_rad: [0.0, 0.0, 0.0]

graph:
  leader: [1, 1, 1]            # b_i: every agent hears the leader (centralized)
  adjacency:                   # a_ij: agent i hears agent j; none here
    - [0, 0, 0]
    - [0, 0, 0]
    - [0, 0, 0]

admittance:                    # paper IV.A: M_d = 0.5 I6, D_d = 2 sqrt(K_d) I6, K_d = 60 I6
  inertia: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
  damping: [15.491933384829668, 15.491933384829668, 15.491933384829668,
            15.491933384829668, 15.491933384829668, 15.491933384829668]
  stiffness: [60.0, 60.0, 60.0, 60.0, 60.0, 60.0]

ntsm:                          # paper IV.A: alpha = 5/3, beta = 1, kappa = 10, k_s = 200
  alpha_numerator_p: 5
  alpha_denominator_q: 3
  beta: 1.0
  kappa: 10.0
  k_s: 200.0

trajectory:                    # paper IV.A waypoints; timing from model 4
  waypoints_m:
    - [0.0, 0.0, 0.06]
    - [0.02, 0.0, 0.06]
    - [-0.02, -0.02, 0.06]
    - [0.0, 0.02, 0.06]
  # model 4 asks for legs of about 4 s with 1 s ramps: 15 mm/s and 15 mm/s^2 give exactly 1 s
  # ramps and 4.0 s on the 44.7 mm legs (2.3 s on the 20 mm legs).
  max_speed_m_s: 0.015
  max_acceleration_m_s2: 0.015
  initial_hold_s: 2.0          # model 4
  waypoint_hold_s: 2.0         # model 4
  return_to_start: true        # model 4: back to x_d1
  final_hold_s: 0.0            # the object then rests at x_d1 until duration_s

external_force:
  # model 4: smooth pulses of about 1 N along each world axis in turn, a few seconds each, the y
  # pulse at about 18 s (the paper's text). 0.5 s raised-cosine ramps, 2 s plateaus.
  sensing: grasp_share         # h_ei = agent i's block of G^+ h_e (model 4)
  settle_window_s: 0.5         # the settled deflection is the mean over the plateau's last 0.5 s
  pulses:
    - {start_s: 8.0, duration_s: 3.0, ramp_s: 0.5, force_n: [1.0, 0.0, 0.0]}
    - {start_s: 16.5, duration_s: 3.0, ramp_s: 0.5, force_n: [0.0, 1.0, 0.0]}
    - {start_s: 26.0, duration_s: 3.0, ramp_s: 0.5, force_n: [0.0, 0.0, 1.0]}

communication_delay:           # no inter-agent channel in this case
  enabled: false
  mean_s: 0.0
  amplitude_s: 0.0
  period_range_s: [1.0, 3.0]
  seed: 1

realtime:                       # `coop launch --mode realtime` only (docs/benchmarks.md, Real time
                                # under load)
  agent_phase: 0.1              # agents wake 0.1 periods after the simulator publishes (its
                                # schedule read from the states' wall stamps); a state not in
                                # yet is waited for until answer_window
  answer_window: 0.9            # the simulator integrates with the commands that arrived within
                                # 0.9 periods of its publication, older ones held (0.8 left
                                # 0.6-1.5 % of them out; docs/benchmarks.md, Real time under load)
  stale_periods: 3              # an input older than 3 periods triggers the safe action
  agent_lost_after_s: 0.05      # an agent silent for 50 periods is lost to the others, who
                                # share its load (docs/faults_model.md); heard again, it is back
  liveliness_lease_s: 0.25      # every node's writers assert AUTOMATIC liveliness with this
                                # lease; where Fast DDS finds a dead writer by it (3.x), a lapse
                                # is a loss and agent_lost_after_s gives way to the step timeout.
                                # Twice the longest stop of a live node measured under the real-
                                # time bench's load (stress-ng and cyclictest: 100-123 ms; a
                                # 0.1 s lease lapsed for a live simulator then; docs/faults.md)
  liveliness_assert_period_s: 0.05  # five assertions per lease
  sensor_rate_hz: 1000          # the simulator's state and external wrench publications; a whole
                                # fraction of the control rate (experiments go down to 100); the
                                # agents still run at the control rate on the newest sample
  injected_delay:               # extra delay on the inter-agent channels, applied by the receiver
    mean_s: 0.0                 # in wall time (experiments/delay_margin.yaml); 0: none. Same
    amplitude_s: 0.0            # form as communication_delay, which it adds to
    period_range_s: [1.0, 3.0]
    seed: 20240602
  # Host settings, down to recorder_cpus: each host may set its own (the scenario digest
  # that nodes compare leaves them out).
  simulator_priority: 80        # SCHED_FIFO; the simulator sets the pace
  agent_priority: 70
  recorder_priority: 20         # below the control path, above normal-priority work
  participant_threads: inherit  # inherit: the participant is created from the node's real-time
                                # thread, so every Fast DDS thread inherits its priority;
                                # set_after: each thread is set once the participant exists
  simulator_cpus: []            # CPU affinity per node (all its threads); [] = any CPU
  agent_cpus: []
  recorder_cpus: []
