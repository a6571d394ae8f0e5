add_executable(test_lockstep_runtime test_lockstep_runtime.cpp)
target_link_libraries(test_lockstep_runtime PRIVATE coop_runtime GTest::gtest_main coop_warnings)
target_compile_definitions(test_lockstep_runtime PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                         COOP_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
gtest_discover_tests(test_lockstep_runtime PROPERTIES LABELS slow DISCOVERY_TIMEOUT 30)
