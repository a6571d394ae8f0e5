name: every-key
description: each top-level key once
duration_s: 0.5
repeats: 2
scenarios: [../scenarios/centralized.yaml, ../scenarios/decentralized.yaml]
profiles: [shm_best_effort, udp_loopback]
profiles_file: ../profiles/coop.xml
cyclictest: true
variants:
  damped: ["admittance.damping=[31, 31, 31, 31, 31, 31]"]
fixed:
  mode: realtime
  reliability: best_effort
matrix:
  control_rate_hz: [1000, 2000]
  load: [idle, cpu, disk]
  variant: [damped]
  delay_mean_s: [0, 0.1]
  delay_amplitude_s: [0]
targets:
  idle: {safe_torque_percent_max: 0.1, commands_in_period_percent_min: 99}
  cpu: &loaded {agent_jitter_vs_bound_max: 1}
  disk: *loaded
