# DDS Security between the containers: docker-compose.yml plus the run's security folder
# (scripts/make_security.sh, on the host) mounted read-only into every node, and the
# container_secure profile set (profiles/containers.xml: container_udp with the built-in
# PKI-DH, access-control and AES-GCM plugins). Every sample between the containers is encrypted
# and each node may write and read only what its permissions grant (docs/security.md).
#
#   scripts/make_security.sh --out ~/.cache/coop-dds/security
#   export COOP_PROFILE=container_secure COOP_SECURITY_DIR=~/.cache/coop-dds/security
#   docker-compose -p coop-secure -f docker/docker-compose.yml -f docker/docker-compose.secure.yml \
#     up --exit-code-from recorder
#
# tests/docker/test_compose_netns.py --secure runs these services in network namespaces.

x-secure: &secure
  environment:
    COOP_SECURITY_DIR: /run/coop-security
  volumes:
    - "${COOP_SECURITY_DIR:?set COOP_SECURITY_DIR to the folder scripts/make_security.sh made}:/run/coop-security:ro"

services:
  simulator: *secure
  agent_1: *secure
  agent_2: *secure
  agent_3: *secure
  recorder: *secure
