# Resource limits for real time as a user other than root, on top of docker-compose.realtime.yml
# (COOP_UID and COOP_GID set to that user): locked memory without limit and SCHED_FIFO
# priorities up to 99, which a non-root process needs even with the capabilities added.
#
#   docker-compose -f docker/docker-compose.yml -f docker/docker-compose.realtime.yml \
#     -f docker/docker-compose.realtime-limits.yml up --exit-code-from recorder
#
# Only an engine allowed to raise its containers' hard limits (CAP_SYS_RESOURCE) can start
# these: others refuse every container ("error setting rlimit type 8" or "type 14": operation
# not permitted), as this project's test VM does. With the four-arm file, add agent_4 too.

x-limits: &limits
  ulimits:
    memlock: -1
    rtprio: 99

services:
  simulator: *limits
  agent_1: *limits
  agent_2: *limits
  agent_3: *limits
  recorder: *limits
