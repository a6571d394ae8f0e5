# The multi-container scenario: the simulator, one controller per arm and the recorder, each in
# its own container on a bridge network, so each is its own host and they talk over UDP
# (profiles/containers.xml: unicast discovery to the fixed addresses below, no multicast).
#
#   docker-compose -f docker/docker-compose.yml build
#   docker-compose -f docker/docker-compose.yml up          # lockstep, scenarios/centralized.yaml
#   COOP_SCENARIO=scenarios/decentralized.yaml docker-compose -f docker/docker-compose.yml up
#
# Every container exits by itself when the run is over; the recorder writes results/<name>/
# on the host (the run folder of `coop run`: timeseries.csv, scenario.yaml, summary.json).
# A container that dies makes its peers stop with an error naming it after --step-timeout.
# tests/docker/test_compose_netns.py runs these very services in network namespaces, with
# these addresses, commands and environment, and checks the result against `coop run`.
# Same host with shared memory instead: docker-compose.shm.yml.

x-node: &node
  image: coop-dds:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile
  working_dir: /opt/coop-dds
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /opt/coop-dds/profiles/containers.xml

services:
  simulator:
    <<: *node
    command: [coop_simulator, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --profile, container_udp, --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.10}}
  agent_1:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "1",
              --profile, container_udp, --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.11}}
  agent_2:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "2",
              --profile, container_udp, --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.12}}
  agent_3:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "3",
              --profile, container_udp, --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.13}}
  recorder:
    <<: *node
    command: [coop_recorder, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --profile, container_udp, --discovery-timeout, "60",
              --out, "/results/${COOP_RUN_NAME:-centralized_containers}"]
    volumes: ["../results:/results"]
    networks: {coopnet: {ipv4_address: 172.28.0.20}}

networks:
  coopnet:
    ipam:
      config: [{subnet: 172.28.0.0/24}]
