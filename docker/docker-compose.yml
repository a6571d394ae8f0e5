# The multi-container scenario: the simulator, one controller per arm and the recorder, each in
# its own container on a bridge network, so each is its own host and they talk over UDP
# (profiles/containers.xml: unicast discovery to the fixed addresses below, no multicast).
#
#   docker-compose -p coop-udp -f docker/docker-compose.yml build
#   docker-compose -p coop-udp -f docker/docker-compose.yml up --exit-code-from recorder
#
# `up` alone exits 0 whatever the containers did; with --exit-code-from recorder its exit code
# is the recorder's, and the recorder fails when any peer failed (it stops with an error naming
# the silent peer after --step-timeout). Check every container with
#   docker-compose -p coop-udp -f docker/docker-compose.yml ps
# The project name (-p) keeps this file's containers and network apart from those of
# docker-compose.shm.yml, so both can run side by side.
#
# Variables (docs/containers.md):
#   COOP_SCENARIO  scenario file inside the image     (default scenarios/centralized.yaml)
#   COOP_MODE      lockstep or realtime                (default lockstep)
#   COOP_PROFILE   profile set of profiles/containers.xml (default container_udp; real time:
#                  container_udp_best_effort)
#   COOP_RUN_NAME  run folder under results/           (default centralized_containers)
#   COOP_UID, COOP_GID  user and group the containers run as, so that results/ belongs to
#                  the invoking user: COOP_UID=$(id -u) COOP_GID=$(id -g) (default root)
#   COOP_DEBIAN_RELEASE  the image's Debian release when it is built: 13 (Fast DDS 3.1.2) or 12
#                  (Fast DDS 2.9.1)                     (default 13)
# Four arms: add docker-compose.four_arms.yml (agent_4) and a four-arm scenario.
#
# Every container exits by itself when the run is over; the recorder writes results/<name>/
# on the host (the run folder of `coop run`: timeseries.csv, scenario.yaml, summary.json).
# Real time: SYS_NICE lets a node that runs as root (COOP_UID=0) raise its loop to SCHED_FIFO;
# memlock lets it lock its memory. No rtprio limit is set: an engine whose own hard limit is
# lower refuses to start every container that asks for one.
# tests/docker/test_compose_netns.py runs these very services in network namespaces, with
# these addresses, commands and environment, and checks the result against `coop run`;
# scripts/test_containers.sh runs them on a Docker engine of its own.
# Same host with shared memory instead: docker-compose.shm.yml.

x-node: &node
  image: coop-dds:latest
  working_dir: /opt/coop-dds
  user: "${COOP_UID:-0}:${COOP_GID:-0}"
  cap_add: [SYS_NICE]
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /opt/coop-dds/profiles/containers.xml

services:
  simulator:
    <<: *node
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args: {DEBIAN_RELEASE: "${COOP_DEBIAN_RELEASE:-13}"}
    command: [coop_simulator, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_udp}",
              --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.10}}
  agent_1:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "1",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_udp}",
              --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.11}}
  agent_2:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "2",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_udp}",
              --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.12}}
  agent_3:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "3",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_udp}",
              --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.13}}
  recorder:
    <<: *node
    command: [coop_recorder, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_udp}",
              --discovery-timeout, "60",
              --out, "/results/${COOP_RUN_NAME:-centralized_containers}"]
    volumes: ["../results:/results"]
    networks: {coopnet: {ipv4_address: 172.28.0.20}}

networks:
  coopnet:
    ipam:
      config: [{subnet: 172.28.0.0/24}]
