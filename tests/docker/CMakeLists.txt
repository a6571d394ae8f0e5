# The compose scenario: both compose files are valid for Debian's docker-compose, and the
# services of docker-compose.yml run as separate hosts (network namespaces, no Docker engine).
foreach(compose docker-compose.yml docker-compose.shm.yml)
  add_test(NAME DockerCompose.Validates/${compose}
           COMMAND docker-compose -f ${PROJECT_SOURCE_DIR}/docker/${compose} config -q)
  set_tests_properties(DockerCompose.Validates/${compose} PROPERTIES LABELS docker)
  add_test(NAME DockerCompose.Validates/${compose}+realtime
           COMMAND docker-compose -f ${PROJECT_SOURCE_DIR}/docker/${compose}
                   -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.realtime.yml config -q)
  set_tests_properties(DockerCompose.Validates/${compose}+realtime PROPERTIES LABELS docker)
  add_test(NAME DockerCompose.Validates/${compose}+realtime+limits
           COMMAND docker-compose -f ${PROJECT_SOURCE_DIR}/docker/${compose}
                   -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.realtime.yml
                   -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.realtime-limits.yml config -q)
  set_tests_properties(DockerCompose.Validates/${compose}+realtime+limits PROPERTIES LABELS docker)
endforeach()
add_test(NAME DockerCompose.ServicesRunAsSeparateHostsAndMatchTheInProcessRun
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_netns.py
                 --build-dir ${PROJECT_BINARY_DIR})
set_tests_properties(DockerCompose.ServicesRunAsSeparateHostsAndMatchTheInProcessRun
                     PROPERTIES LABELS "docker;slow" RUN_SERIAL TRUE TIMEOUT 300)
# Real time between the same hosts (docker-compose.realtime.yml, container_udp_best_effort):
# 5 s through scripts/realtime_targets.py, judging that no node is lost and every node runs at
# its priority, its timing reported (a node silent for a moment and heard again, a stall of the
# VM, among it): judged, a 5 s run missed it in the Debian 13 root once in
# three suites (docs/containers.md). The 35 s runs of docs/containers.md judge every target
# (--seconds 35 --scenario FILE).
add_test(NAME DockerCompose.RealTimeServicesRunAtTheirPrioritiesAndLoseNoNode
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_netns.py
                 --build-dir ${PROJECT_BINARY_DIR} --realtime --timing-reported --seconds 5)
set_tests_properties(DockerCompose.RealTimeServicesRunAtTheirPrioritiesAndLoseNoNode
                     PROPERTIES LABELS "docker;slow;timing" RUN_SERIAL TRUE TIMEOUT 300)
# The same in real time through the two discovery servers (container_ds_best_effort), the
# first one killed 2 s after discovery: no node may count another lost, and every node runs at
# its priority. Its timing is reported, not judged: that 5 s or 20 s runs through the servers
# met the 0.1 % safe-torque target too seldom to be a test is in docs/containers.md.
add_test(NAME DockerCompose.RealTimeThroughDiscoveryServersLosesNothingWhenOneGoes
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_netns.py
                 --build-dir ${PROJECT_BINARY_DIR} --realtime --timing-reported --seconds 5
                 --discovery-server --kill-server-after 2)
set_tests_properties(DockerCompose.RealTimeThroughDiscoveryServersLosesNothingWhenOneGoes
                     PROPERTIES LABELS "docker;slow;timing" RUN_SERIAL TRUE TIMEOUT 300)
# Discovery through two discovery servers (docker-compose.discovery-server.yml, the
# container_ds set, no peer list); the first server is killed during the run: matched
# endpoints need no server, so this one shows only that the loss disturbs nothing.
add_test(NAME DockerCompose.Validates/docker-compose.yml+discovery-server
         COMMAND docker-compose -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.yml
                 -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.discovery-server.yml config -q)
set_tests_properties(DockerCompose.Validates/docker-compose.yml+discovery-server
                     PROPERTIES LABELS docker ENVIRONMENT COOP_PROFILE=container_ds)
add_test(NAME DockerCompose.DiscoveryServersWithOneLostMatchTheInProcessRun
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_netns.py
                 --build-dir ${PROJECT_BINARY_DIR} --discovery-server)
set_tests_properties(DockerCompose.DiscoveryServersWithOneLostMatchTheInProcessRun
                     PROPERTIES LABELS "docker;slow" RUN_SERIAL TRUE TIMEOUT 300)
# The first server killed before any node starts: every node discovers through the backup
# alone, which a run with both servers killed shows it needs (it fails, docs/containers.md).
add_test(NAME DockerCompose.DiscoveryThroughTheBackupAloneMatchesTheInProcessRun
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_netns.py
                 --build-dir ${PROJECT_BINARY_DIR} --discovery-server --kill-server before)
set_tests_properties(DockerCompose.DiscoveryThroughTheBackupAloneMatchesTheInProcessRun
                     PROPERTIES LABELS "docker;slow" RUN_SERIAL TRUE TIMEOUT 300)
# DDS Security between the hosts (docker-compose.secure.yml, the container_secure set, a
# security folder the test makes).
add_test(NAME DockerCompose.Validates/docker-compose.yml+secure
         COMMAND docker-compose -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.yml
                 -f ${PROJECT_SOURCE_DIR}/docker/docker-compose.secure.yml config -q)
set_tests_properties(DockerCompose.Validates/docker-compose.yml+secure
                     PROPERTIES LABELS docker
                     ENVIRONMENT COOP_SECURITY_DIR=/nonexistent)
add_test(NAME DockerCompose.SecureServicesMatchTheInProcessRun
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_compose_netns.py
                 --build-dir ${PROJECT_BINARY_DIR} --secure)
set_tests_properties(DockerCompose.SecureServicesMatchTheInProcessRun
                     PROPERTIES LABELS "docker;slow" RUN_SERIAL TRUE TIMEOUT 300)
# The same services on a real Docker engine (scripts/test_containers.sh starts one in a
# network namespace of its own, builds the image, runs both compose files and checks the root
# namespace is unchanged). Label `engine`: scripts/test.sh leaves it out; run it with
#   ctest --test-dir build -L engine --output-on-failure
add_test(NAME DockerCompose.RunsOnARealEngineAndMatchesTheInProcessRun
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/test_containers.sh)
set_tests_properties(DockerCompose.RunsOnARealEngineAndMatchesTheInProcessRun
                     PROPERTIES LABELS "docker;engine;slow" RUN_SERIAL TRUE TIMEOUT 5400)
