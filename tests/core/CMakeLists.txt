function(coop_core_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest_main coop_warnings)
  target_compile_definitions(${name} PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS "core;${ARG_LABELS}" DISCOVERY_TIMEOUT 30)
endfunction()

coop_core_test(test_phantom_omni SOURCES test_phantom_omni.cpp LIBRARIES coop_model coop_scenario)
