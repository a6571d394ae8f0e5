# DDS Security between the containers: docker-compose.yml plus the run's security folder
# (scripts/make_security.sh, on the host) mounted read-only into every node, and the
# container_secure profile set (profiles/containers.xml: container_udp with the built-in
# PKI-DH, access-control and AES-GCM plugins). Every sample between the containers is encrypted
# and each node may write and read only what its permissions grant (docs/security.md).
#
#   scripts/make_security.sh --out ~/.cache/coop-dds/security
#   export COOP_SECURITY_DIR=~/.cache/coop-dds/security
#   docker-compose -p coop-secure -f docker/docker-compose.yml -f docker/docker-compose.secure.yml \
#     up --exit-code-from recorder
#
# The commands name the folder with --security-dir, so a COOP_PROFILE without security is
# refused by name instead of running in the clear. tests/docker/test_compose_netns.py --secure
# runs these services in network namespaces.

x-secure: &secure
  volumes:
    - "${COOP_SECURITY_DIR:?set COOP_SECURITY_DIR to the folder scripts/make_security.sh made}:/run/coop-security:ro"

services:
  simulator:
    <<: *secure
    command: [coop_simulator, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_secure}",
              --security-dir, /run/coop-security, --discovery-timeout, "60"]
  agent_1:
    <<: *secure
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "1",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_secure}",
              --security-dir, /run/coop-security, --discovery-timeout, "60"]
  agent_2:
    <<: *secure
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "2",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_secure}",
              --security-dir, /run/coop-security, --discovery-timeout, "60"]
  agent_3:
    <<: *secure
    command: [coop_agent, "${COOP_SCENARIO:-scenarios/centralized.yaml}", --agent, "3",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_secure}",
              --security-dir, /run/coop-security, --discovery-timeout, "60"]
  recorder:
    <<: *secure
    command: [coop_recorder, "${COOP_SCENARIO:-scenarios/centralized.yaml}",
              --mode, "${COOP_MODE:-lockstep}", --profile, "${COOP_PROFILE:-container_secure}",
              --security-dir, /run/coop-security, --discovery-timeout, "60",
              --out, "/results/${COOP_RUN_NAME:-centralized_containers}"]
