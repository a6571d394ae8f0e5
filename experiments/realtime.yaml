# The real-time mode as a user meets it: `coop launch --mode realtime`, a process per
# participant, for each scenario, real-time profile set and machine load, beside the machine's
# timer floor (cyclictest at the simulator's priority and period, measured during the run under
# the same load) and beside the lockstep run of the same scenario, which is what real time would
# give with no timing loss at all. The report judges every cell by the targets below.
#   coop experiment experiments/realtime.yaml              (about 10 minutes; 20 with --baseline)
#   coop experiment experiments/realtime.yaml --baseline ../previous/build/src/programs/coop
#   coop experiment experiments/realtime.yaml --set 'matrix.control_rate_hz=[2000]'
#   coop experiment experiments/realtime.yaml --set 'scenarios=[../scenarios/ring_8.yaml]'
# Run it as root (SCHED_FIFO and cyclictest need it), with the machine to itself.
name: realtime
description: Real time at 1 kHz, both cases, shared memory and UDP, idle and under load
duration_s: 15
repeats: 3
scenarios: [../scenarios/centralized.yaml, ../scenarios/decentralized.yaml]
profiles: [shm_best_effort, udp_loopback]   # the real-time sets of profiles/coop.xml
cyclictest: true
matrix:
  control_rate_hz: [1000]
  load: [idle, cpu, disk]
# Per load, on each cell's medians over its repeats. Under load the simulator's wake-up jitter is
# bounded as a multiple of cyclictest's, and the worst agent's by cyclictest's p99 plus the
# simulator's step p99: an agent runs below the simulator on the same two cores, so it may wait
# out a whole step of it.
targets:
  idle:
    safe_torque_percent_max: 0.1
    commands_in_period_percent_min: 99
    object_rms_ratio_max: 1.05
  cpu: &loaded
    safe_torque_percent_max: 1
    commands_in_period_percent_min: 97
    object_rms_ratio_max: 1.10
    sim_jitter_x_cyclictest_max: 1.5
    agent_jitter_vs_bound_max: 1
  disk: *loaded
