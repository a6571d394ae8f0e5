name: keys
duration_s: 1
scenarios: [../scenarios/centralized.yaml]
variants:
  ? [a, b]
  : ["ntsm.beta=2"]
fixed:
  ? {load: cpu}
  : idle
targets:
  ? [idle]
  : {safe_torque_percent_max: 1}
  cpu: {? [x] : 1}
