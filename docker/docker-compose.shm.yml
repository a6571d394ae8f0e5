# The same participants as docker-compose.yml, as containers of one host that share its memory:
# host networking and host IPC together are what let Fast DDS see one host and use its
# shared-memory transport (with host networking alone, discovery works and no data arrives).
# profiles/coop.xml, the default set of each mode; nothing goes over the network.
#
#   docker-compose -f docker/docker-compose.shm.yml up

x-node: &node
  image: coop-dds:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile
  working_dir: /opt/coop-dds
  network_mode: host
  ipc: host
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /opt/coop-dds/profiles/coop.xml

services:
  simulator:
    <<: *node
    command: [coop_simulator, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --discovery-timeout, "60"]
  agent_1:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "1",
              --discovery-timeout, "60"]
  agent_2:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "2",
              --discovery-timeout, "60"]
  agent_3:
    <<: *node
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "3",
              --discovery-timeout, "60"]
  recorder:
    <<: *node
    command: [coop_recorder, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --discovery-timeout, "60",
              --out, "/results/${COOP_RUN_NAME:-centralized_containers_shm}"]
    volumes: ["../results:/results"]
