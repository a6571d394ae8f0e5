# Fuzz targets (docs/fuzzing.md): the scenario, arm-file, profile and experiment loaders, and each IDL type a
# node takes as it comes off the wire. With COOP_FUZZ (a clang build, scripts/fuzz.sh) each is a
# libFuzzer binary fuzz_<target>. In the normal build each target's entry point is linked with a
# replay driver instead (fuzz_<target>_replay), and ctest replays the target's seeds, its
# committed corpus and its regressions (inputs that once failed) on it.
# A target compiles the source files it fuzzes (codec.cpp; profiles.cpp with transports.cpp,
# which names the transports, and parameter/rule.cpp, which checks the overrides) rather than linking its room's library, so the instrumented fuzz
# build compiles only what the targets need.

if(COOP_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COOP_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()

function(coop_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBRARIES;SEEDS" ${ARGN})
  if(COOP_FUZZ)
    set(binary fuzz_${name})
    add_executable(${binary} fuzz_${name}.cpp ${ARG_SOURCES})
    target_link_options(${binary} PRIVATE -fsanitize=fuzzer)
  else()
    set(binary fuzz_${name}_replay)
    add_executable(${binary} fuzz_${name}.cpp replay_main.cpp ${ARG_SOURCES})
    add_test(NAME fuzz_replay_${name}
             COMMAND ${binary} ${ARG_SEEDS} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
                     ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz)
  endif()
  target_include_directories(${binary} PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(${binary} PRIVATE ${ARG_LIBRARIES} coop_warnings)
  target_compile_definitions(${binary} PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

file(GLOB scenario_seeds ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
file(GLOB arm_file_seeds ${PROJECT_SOURCE_DIR}/scenarios/arms/*.yaml)
file(GLOB profiles_seeds ${PROJECT_SOURCE_DIR}/profiles/*.xml)
file(GLOB experiment_seeds ${PROJECT_SOURCE_DIR}/experiments/*.yaml)

coop_fuzz_target(scenario LIBRARIES coop_scenario SEEDS ${scenario_seeds})
coop_fuzz_target(arm_file LIBRARIES coop_scenario SEEDS ${arm_file_seeds})
coop_fuzz_target(profiles SOURCES ${PROJECT_SOURCE_DIR}/src/middleware/profiles.cpp
                 ${PROJECT_SOURCE_DIR}/src/middleware/transports.cpp
                 ${PROJECT_SOURCE_DIR}/src/core/parameter/rule.cpp
                 LIBRARIES ${COOP_FASTDDS} fastcdr SEEDS ${profiles_seeds})
# The experiment file's reader and the tables it reads by (conditions, loads, targets; the QoS
# rows of profiles.cpp; the modes' words), without the runner or the nodes.
coop_fuzz_target(experiment SOURCES ${PROJECT_SOURCE_DIR}/src/runtime/experiment_file.cpp
                 ${PROJECT_SOURCE_DIR}/src/runtime/experiment_values.cpp
                 ${PROJECT_SOURCE_DIR}/src/runtime/experiment_targets.cpp
                 ${PROJECT_SOURCE_DIR}/src/runtime/mode.cpp
                 ${PROJECT_SOURCE_DIR}/src/middleware/profiles.cpp
                 ${PROJECT_SOURCE_DIR}/src/middleware/transports.cpp
                 LIBRARIES coop_scenario ${COOP_FASTDDS} fastcdr SEEDS ${experiment_seeds})
coop_fuzz_target(wire SOURCES ${PROJECT_SOURCE_DIR}/src/runtime/codec.cpp
                 LIBRARIES coop_idl coop_sim)

if(NOT COOP_FUZZ)
  # Rewrites the wire target's seeds: fuzz_make_wire_seeds tests/fuzz/corpus/wire. Built with
  # everything else, so that it keeps compiling as the codec changes.
  add_executable(fuzz_make_wire_seeds make_wire_seeds.cpp ${PROJECT_SOURCE_DIR}/src/runtime/codec.cpp)
  target_include_directories(fuzz_make_wire_seeds PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_link_libraries(fuzz_make_wire_seeds PRIVATE coop_idl coop_sim coop_warnings)
endif()
