# The runtime room's tests. Unit tests of its parts (codec, inbox, event pump, scheduling)
# without DDS or with a fake peer; then nodes over each transport, and the programs.
function(coop_runtime_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE coop_runtime GTest::gtest_main coop_warnings)
  target_compile_definitions(${name} PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COOP_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                                             COOP_BINARY="$<TARGET_FILE:coop>")
endfunction()

coop_runtime_test(test_codec)
gtest_discover_tests(test_codec PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
coop_runtime_test(test_child_process)
gtest_discover_tests(test_child_process PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
coop_runtime_test(test_command_line)
target_compile_definitions(test_command_line PRIVATE COOP_VERSION="${PROJECT_VERSION}")
add_dependencies(test_command_line coop coop_simulator coop_agent coop_recorder)
gtest_discover_tests(test_command_line PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
coop_runtime_test(test_peer_watch)
gtest_discover_tests(test_peer_watch PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
coop_runtime_test(test_lockstep_parts)
gtest_discover_tests(test_lockstep_parts PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
coop_runtime_test(test_experiment_file)
gtest_discover_tests(test_experiment_file PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)

# Runs over processes and real-time nodes: one at a time, so they do not compete for the cores.
coop_runtime_test(test_lockstep_runtime)
add_dependencies(test_lockstep_runtime coop coop_simulator coop_agent coop_recorder)
gtest_discover_tests(test_lockstep_runtime PROPERTIES LABELS slow RUN_SERIAL TRUE
                                                      DISCOVERY_TIMEOUT 30)

coop_runtime_test(test_fake_peers)
gtest_discover_tests(test_fake_peers PROPERTIES LABELS timing RUN_SERIAL TRUE
                                                DISCOVERY_TIMEOUT 30)

coop_runtime_test(test_wire_validation)
gtest_discover_tests(test_wire_validation PROPERTIES LABELS middleware DISCOVERY_TIMEOUT 30)

# Real-time and multi-process runs compete for the two cores: keep them one at a time. Label
# `timing`: the tests whose verdict depends on a real-time loop keeping its period
# (scripts/soak_timing_tests.sh repeats them under load).
coop_runtime_test(test_runtime_processes)
add_dependencies(test_runtime_processes coop coop_simulator coop_agent coop_recorder)
target_compile_definitions(test_runtime_processes PRIVATE COOP_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(test_runtime_processes PROPERTIES LABELS timing RUN_SERIAL TRUE
                                                       DISCOVERY_TIMEOUT 30)

# `coop experiment` end to end: real-time launches as child processes, one test at a time.
coop_runtime_test(test_experiment_run)
add_dependencies(test_experiment_run coop coop_simulator coop_agent coop_recorder)
gtest_discover_tests(test_experiment_run PROPERTIES LABELS slow RUN_SERIAL TRUE
                                                    DISCOVERY_TIMEOUT 30)

# Bad samples in a running carry (docs/faults.md): a rogue publisher, bad states at a node.
coop_runtime_test(test_faults_realtime)
add_dependencies(test_faults_realtime coop coop_simulator coop_agent coop_recorder)
gtest_discover_tests(test_faults_realtime PROPERTIES LABELS timing RUN_SERIAL TRUE
                                                     DISCOVERY_TIMEOUT 30)
# Nodes that die or stop mid-run (docs/faults.md, Nodes lost).
coop_runtime_test(test_nodes_lost)
add_dependencies(test_nodes_lost coop coop_simulator coop_agent coop_recorder)
gtest_discover_tests(test_nodes_lost PROPERTIES LABELS timing RUN_SERIAL TRUE
                                                DISCOVERY_TIMEOUT 30)
# An agent lost mid-carry, and restarted (docs/faults_model.md, section 7).
coop_runtime_test(test_agent_lost)
add_dependencies(test_agent_lost coop coop_simulator coop_agent coop_recorder)
gtest_discover_tests(test_agent_lost PROPERTIES LABELS timing RUN_SERIAL TRUE
                                                DISCOVERY_TIMEOUT 30)

coop_runtime_test(test_topology)
gtest_discover_tests(test_topology PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)

# Discovery's wait counts the run's nodes, not listeners outside the run.
coop_runtime_test(test_discovery_wait)
gtest_discover_tests(test_discovery_wait PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
coop_runtime_test(test_mode_checks)
gtest_discover_tests(test_mode_checks PROPERTIES LABELS runtime DISCOVERY_TIMEOUT 30)
