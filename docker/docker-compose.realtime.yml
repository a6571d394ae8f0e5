# Real time for the services of docker-compose.yml or docker-compose.shm.yml: each node may lock
# its memory and raise its loop (and the DDS threads it creates) to SCHED_FIFO. Add it after the
# base file, with the nodes running as root:
#
#   COOP_UID=0 COOP_GID=0 COOP_MODE=realtime COOP_PROFILE=container_udp_best_effort \
#     docker-compose -p coop-udp -f docker/docker-compose.yml -f docker/docker-compose.realtime.yml \
#     up --exit-code-from recorder
#
# - IPC_LOCK and SYS_NICE let root in the container call mlockall and take SCHED_FIFO whatever
#   its resource limits say.
# - cpu_rt_runtime: on a kernel with real-time group scheduling (cgroup v1 and
#   CONFIG_RT_GROUP_SCHED), a container's cgroup has no real-time time of its own, and
#   SCHED_FIFO is refused (EPERM) even to root with SYS_NICE. Each service gets a share of every
#   rt period, on each CPU it runs on; the engine must hold the sum of the shares, which dockerd
#   is given with `--cpu-rt-runtime=950000` of its 1 s period (the kernel's whole real-time
#   time: scripts/test_containers.sh does so). The shares follow
#       share = h * c / (N * T)
#   with c a node's CPU time per control period T (`cpu_us_per_period` in its statistics), N
#   the CPUs its threads spread over (2 here) and h the headroom, the sum at most 0.95: the
#   costs measured in containers (docs/containers.md, Real-time budgets) leave h = 1.3-1.4.
#   Debian's own kernel has no real-time group scheduling (CONFIG_RT_GROUP_SCHED is not set),
#   nor has cgroup v2: there the cgroup files do not exist; drop these lines.
# - cpu_rt_period: a container that has spent its share on a CPU stops there until the next
#   period. With 10 ms periods the agents' 1 ms shares ran out in 7 % of 50 ms samples and
#   most commands of the decentralized case came late; with 100 ms a share covered most
#   bursts, but a node whose load rose for a few hundred milliseconds (at start-up, or as the
#   engine paused or killed a neighbour) still had single threads held ~100 ms at a time; with
#   1 s periods the same shares passed 10 of 10 real-time runs beside 9 of 10 with 100 ms in the
#   same session, and 24 of 25 in all (docs/containers.md, Real-time budgets). A share spent in full now stops its
#   node for the rest of the second: the shares' headroom is what keeps that from happening.
# - A user other than root also needs resource limits: docker-compose.realtime-limits.yml, which
#   only an engine with CAP_SYS_RESOURCE can grant.
# With the four-arm file, give agent_4 the agents' block as well, and every agent 110000: four
# at 150000 would pass the engine's 0.95.

x-realtime: &realtime
  cap_add: [SYS_NICE, IPC_LOCK]
  cpu_rt_period: 1000000  # [us]
  cpu_rt_runtime: 150000  # [us] of SCHED_FIFO time per period: 0.15 of each CPU

services:
  simulator:
    <<: *realtime
    cpu_rt_runtime: 400000  # the plant, and every agent's command in: 0.40
  agent_1: *realtime
  agent_2: *realtime
  agent_3: *realtime
  recorder:
    <<: *realtime
    cpu_rt_runtime: 100000  # the plant status in, a row out: 0.10
