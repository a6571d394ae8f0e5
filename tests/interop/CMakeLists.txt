# A second DDS vendor reads a run: Eclipse Cyclone DDS from Debian's cyclonedds-dev and its idlc
# (cyclonedds-tools). Without them the test is not built, and CMake says so.
find_package(CycloneDDS CONFIG QUIET)
if(NOT CycloneDDS_FOUND)
  message(STATUS "coop: Cyclone DDS not found: the interop test is not built "
                 "(scripts/setup.sh --test installs it)")
  return()
endif()

# The project's IDL as Cyclone's C types, in the build tree.
set(coop_cyclone_idl agent.idl bounds.idl geometry.idl header.idl)
list(TRANSFORM coop_cyclone_idl PREPEND ${PROJECT_SOURCE_DIR}/idl/)
idlc_generate(TARGET coop_cyclone_msg FILES ${coop_cyclone_idl}
              INCLUDES ${PROJECT_SOURCE_DIR}/idl)

enable_language(C)
add_executable(cyclone_probe cyclone_probe.c)
target_link_libraries(cyclone_probe PRIVATE CycloneDDS::ddsc coop_cyclone_msg)
target_compile_definitions(cyclone_probe PRIVATE COOP_PROBE_READS_STATE)

# Domain 220: outside the range the other tests hash their names into (10 .. 209).
add_test(NAME CycloneInterop.EveryTopicIsDiscoveredWithItsQosAndAStateIsRead
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_cyclone_interop.py
                 $<TARGET_FILE:coop> $<TARGET_FILE:cyclone_probe> 220)
set_tests_properties(CycloneInterop.EveryTopicIsDiscoveredWithItsQosAndAStateIsRead
                     PROPERTIES LABELS "middleware;slow" RUN_SERIAL TRUE TIMEOUT 120)
