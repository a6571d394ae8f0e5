# The sensor topics (state and external wrench) published below the 1 kHz control rate, the
# controllers still at 1 kHz on the newest sample they hold, centralized case, shared memory.
#   coop experiment experiments/sensor_rate.yaml     (about 4 minutes)
name: sensor_rate
description: State and wrench at 1000 down to 100 Hz, control at 1 kHz, centralized case
duration_s: 20
repeats: 2
scenarios: [../scenarios/centralized.yaml]
profiles: [shm_best_effort]
matrix:
  sensor_rate_hz: [1000, 500, 250, 100]
