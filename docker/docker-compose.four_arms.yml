# Four arms: docker-compose.yml plus a fourth controller at the address profiles/containers.xml
# reserves for it (172.28.0.14). Every service reads COOP_SCENARIO, which must name a scenario
# with four agents:
#
#   export COOP_SCENARIO=scenarios/four_arms.yaml COOP_RUN_NAME=four_arms_containers
#   docker-compose -p coop-four -f docker/docker-compose.yml -f docker/docker-compose.four_arms.yml \
#     up --exit-code-from recorder

services:
  agent_4:
    image: coop-dds:latest
    working_dir: /opt/coop-dds
    user: "${COOP_UID:-0}:${COOP_GID:-0}"
    cap_add: [SYS_NICE]
    environment:
      FASTRTPS_DEFAULT_PROFILES_FILE: /opt/coop-dds/profiles/containers.xml
    command: [coop_agent, "${COOP_SCENARIO:?set COOP_SCENARIO to a four-arm scenario, e.g. scenarios/four_arms.yaml}",
              --agent, "4",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_udp}",
              --discovery-timeout, "60"]
    networks: {coopnet: {ipv4_address: 172.28.0.14}}
