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
#   CONFIG_RT_GROUP_SCHED, as Debian's), a container's cgroup has no real-time time of its own,
#   and SCHED_FIFO is refused (EPERM) even to root with SYS_NICE. Each service gets a share of
#   every 10 ms here; the engine must hold the sum of the shares (0.85 of a CPU), which dockerd
#   is given with `--cpu-rt-runtime=900000` of its 1 s period (scripts/test_containers.sh does
#   so). Where the file does not exist (cgroup v2), drop these lines.
# - cpu_rt_period: a container that has spent its share stops until the next period. With the
#   kernel's 1 s period a node stopped for most of a second: past the liveliness lease of
#   Fast DDS 3, so its peers counted it lost (the simulator at step 477 of a 2 s run, 100-159 ms
#   after its last state). With 10 ms a stop lasts 9 ms at most (docs/containers.md).
# - A user other than root also needs resource limits: docker-compose.realtime-limits.yml, which
#   only an engine with CAP_SYS_RESOURCE can grant.
# With the four-arm file, give agent_4 the agents' block as well.

x-realtime: &realtime
  cap_add: [SYS_NICE, IPC_LOCK]
  cpu_rt_period: 10000  # [us]
  cpu_rt_runtime: 1000  # [us] of SCHED_FIFO time per period

services:
  simulator:
    <<: *realtime
    cpu_rt_runtime: 4000  # the plant, and every agent's command in
  agent_1: *realtime
  agent_2: *realtime
  agent_3: *realtime
  recorder:
    <<: *realtime
    cpu_rt_runtime: 1500  # every topic of the run in
