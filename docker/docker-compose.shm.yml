# The same participants as docker-compose.yml, as containers of one host that share its memory:
# host networking and host IPC together are what let Fast DDS see one host and use its
# shared-memory transport (with host networking alone, discovery works and no data arrives).
# The host's PID namespace too: Fast DDS's shared segments take a process-shared recursive
# mutex, which glibc gives to a thread whose id matches the owner's, and containers with PID
# namespaces of their own number their threads alike (1, 2, ...), so two nodes could hold it at
# once; their segments broke and nodes crashed at start (docs/containers.md).
# profiles/coop.xml; nothing goes over the network.
#
#   docker-compose -p coop-shm -f docker/docker-compose.shm.yml up --exit-code-from recorder
#
# The image is docker-compose.yml's (build it with that file first). The variables are those of
# docker-compose.yml, with the profile sets of profiles/coop.xml: COOP_PROFILE defaults to
# reliable (lockstep between processes); real time: shm_best_effort.
# --exit-code-from recorder gives the recorder's exit code; `up` alone exits 0 whatever happened.

x-node: &node
  image: coop-dds:latest
  working_dir: /opt/coop-dds
  network_mode: host
  ipc: host
  pid: host
  user: "${COOP_UID:-0}:${COOP_GID:-0}"
  cap_add: [SYS_NICE]
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /opt/coop-dds/profiles/coop.xml

services:
  simulator:
    <<: *node
    command: [coop_simulator, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-reliable}",
              --discovery-timeout, "60"]
  agent_1:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "1",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-reliable}",
              --discovery-timeout, "60"]
  agent_2:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "2",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-reliable}",
              --discovery-timeout, "60"]
  agent_3:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "3",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-reliable}",
              --discovery-timeout, "60"]
  recorder:
    <<: *node
    command: [coop_recorder, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-reliable}",
              --discovery-timeout, "60",
              --out, "/results/${COOP_RUN_NAME:-centralized_containers_shm}"]
    volumes: ["../results:/results"]
