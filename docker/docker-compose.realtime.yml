# Real-time limits for the services of docker-compose.yml or docker-compose.shm.yml, on an
# engine allowed to grant them: locked memory without limit (mlockall) and SCHED_FIFO
# priorities up to 99. Add it after the base file:
#
#   COOP_MODE=realtime COOP_PROFILE=container_udp_best_effort docker-compose -p coop-udp \
#     -f docker/docker-compose.yml -f docker/docker-compose.realtime.yml up --exit-code-from recorder
#
# The base files ask for neither: runc raises a container's limits from the engine's own, and an
# engine whose hard limits are lower (no CAP_SYS_RESOURCE, as in a VM or a rootless engine)
# refuses to start any container that asks ("error setting rlimit type 8", RLIMIT_MEMLOCK, or
# type 14, RLIMIT_RTPRIO: operation not permitted). Without them a node runs on: it warns that
# mlockall failed, and one refused SCHED_FIFO runs at normal priority and says so.
# With the four-arm file, give agent_4 the same block.

x-realtime: &realtime
  cap_add: [SYS_NICE, IPC_LOCK]
  ulimits:
    memlock: -1
    rtprio: 99

services:
  simulator: *realtime
  agent_1: *realtime
  agent_2: *realtime
  agent_3: *realtime
  recorder: *realtime
