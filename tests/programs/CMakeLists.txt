add_executable(test_lockstep_runtime test_lockstep_runtime.cpp)
target_link_libraries(test_lockstep_runtime PRIVATE coop_runtime GTest::gtest_main coop_warnings)
target_compile_definitions(test_lockstep_runtime PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                         COOP_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(test_lockstep_runtime PROPERTIES LABELS slow DISCOVERY_TIMEOUT 30)

add_executable(test_runtime_processes test_runtime_processes.cpp)
target_link_libraries(test_runtime_processes PRIVATE coop_runtime GTest::gtest_main coop_warnings)
target_compile_definitions(test_runtime_processes PRIVATE COOP_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}"
                                                          COOP_BINARY="$<TARGET_FILE:coop>")
add_dependencies(test_runtime_processes coop coop_simulator coop_agent coop_recorder)
# Real-time and multi-process runs compete for the two cores: keep them one at a time.
gtest_discover_tests(test_runtime_processes PROPERTIES LABELS slow RUN_SERIAL TRUE DISCOVERY_TIMEOUT 30)

add_executable(test_wire_validation test_wire_validation.cpp)
target_link_libraries(test_wire_validation PRIVATE coop_runtime GTest::gtest_main coop_warnings)
gtest_discover_tests(test_wire_validation PROPERTIES LABELS middleware DISCOVERY_TIMEOUT 30)
