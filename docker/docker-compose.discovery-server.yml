# Discovery through Fast DDS's discovery server instead of the peer list: docker-compose.yml
# plus two servers (fast-discovery-server of fastdds-tools, server ids 0 and 1), each its own
# service, and the container_ds profile set (profiles/containers.xml), whose participants are
# clients of both. No peer list, no multicast; either server alone keeps the run going.
#
#   export COOP_PROFILE=container_ds
#   docker-compose -p coop-ds -f docker/docker-compose.yml \
#     -f docker/docker-compose.discovery-server.yml up --exit-code-from recorder
#
# The servers run until they are stopped (docker-compose down); the nodes exit by themselves.
# tests/docker/test_compose_netns.py --discovery-server runs these services in network
# namespaces, kills the first server during the run and checks the run against `coop run`.

x-server: &server
  image: coop-dds:latest
  user: "${COOP_UID:-0}:${COOP_GID:-0}"

services:
  discovery_server:
    <<: *server
    command: [fast-discovery-server, -i, "0", -l, 172.28.0.30, -p, "11811"]
    networks: {coopnet: {ipv4_address: 172.28.0.30}}
  discovery_backup:
    <<: *server
    command: [fast-discovery-server, -i, "1", -l, 172.28.0.31, -p, "11811"]
    networks: {coopnet: {ipv4_address: 172.28.0.31}}
