# Every transport with each reliability, on the centralized case (paper IV.B case 1), in real
# time at 1 kHz: what the middleware's path does to the carried object.
#   coop experiment experiments/transports.yaml      (about 9 minutes on a 2-core VM)
name: transports
description: Every transport and reliability on the centralized case, 1 kHz real time
duration_s: 15          # the first leg, the hold and the x force pulse at 8 s
repeats: 3
scenarios: [../scenarios/centralized.yaml]
profiles: [shm_best_effort]   # its QoS (keep last 1, budgets on state and command, no deadline)
matrix:
  # intraprocess: every node a thread of one process; shared_memory: the SHM transport with data
  # sharing off; data_sharing: the writer's history mapped by the reader; udp_loopback: UDPv4
  # on 127.0.0.1.
  transport: [intraprocess, shared_memory, data_sharing, udp_loopback]
  reliability: [best_effort, reliable]
