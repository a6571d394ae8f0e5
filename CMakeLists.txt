cmake_minimum_required(VERSION 3.25)
project(coop_dds VERSION 0.1.0 LANGUAGES CXX)

# Four rooms: src/core (the paper's mathematics, no DDS), src/middleware (types, QoS,
# participants, timing; no control law), src/runtime (nodes, codec, lockstep protocol,
# real-time drivers: joins the two) and src/programs (main and the command line only).

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COOP_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI builds)" OFF)
option(COOP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(COOP_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(COOP_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; see scripts/fuzz.sh)" OFF)

# Warnings apply to the project's own targets only, never to generated code.
add_library(coop_warnings INTERFACE)
target_compile_options(coop_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                               -Wnon-virtual-dtor -Wold-style-cast)
if(COOP_WARNINGS_AS_ERRORS)
  target_compile_options(coop_warnings INTERFACE -Werror)
endif()

if(COOP_FUZZ)
  # Everything is instrumented for coverage and checked by the sanitizers (undefined behaviour
  # aborts); only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
# Fast DDS 3 (Debian 13: package fastdds, Fast CDR 2) or else Fast DDS 2.9 (Debian 12: package
# fastrtps, Fast CDR 1). COOP_FASTDDS is the target every DDS user links; the version
# differences of the code live in include/coop/middleware/fastdds_compat.hpp and idl/.
find_package(fastcdr REQUIRED)
find_package(fastdds 3 QUIET)
if(fastdds_FOUND)
  set(COOP_FASTDDS fastdds)
  set(COOP_FASTDDS_VERSION ${fastdds_VERSION})
  set(COOP_FASTDDS_GEN_MAJOR 4)  # the generator of Fast DDS 3's type support
else()
  find_package(fastrtps 2.9 QUIET)
  if(NOT fastrtps_FOUND)
    message(FATAL_ERROR "Fast DDS not found: coop-dds needs Fast DDS 3 (Debian 13: "
                        "libfastdds-dev) or Fast DDS 2.9 (Debian 12: libfastrtps-dev); "
                        "scripts/setup.sh installs the right one")
  endif()
  set(COOP_FASTDDS fastrtps)
  set(COOP_FASTDDS_VERSION ${fastrtps_VERSION})
  set(COOP_FASTDDS_GEN_MAJOR 2)
endif()
message(STATUS "coop-dds: Fast DDS ${COOP_FASTDDS_VERSION}, Fast CDR ${fastcdr_VERSION}")

# `cmake --install build --prefix P`: the programs in P/bin, and in P/share/coop-dds what they
# read (profiles, scenarios, experiment files and the figure scripts), laid out as in the source
# tree so that the scenarios' and experiments' relative paths hold.
include(GNUInstallDirs)
set(COOP_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/coop-dds)
install(DIRECTORY profiles scenarios experiments DESTINATION ${COOP_INSTALL_DATADIR})
install(PROGRAMS scripts/plot_run.py scripts/experiment_report.py
        DESTINATION ${COOP_INSTALL_DATADIR}/scripts)
# Their modules: the run folder's declared format and its reader, and the experiment report's
# parts.
install(FILES scripts/run_folder.py scripts/run_folder.json scripts/experiment_results.py
              scripts/experiment_groups.py scripts/experiment_plots.py
              scripts/experiment_realtime.py scripts/experiment_tracks.py
        DESTINATION ${COOP_INSTALL_DATADIR}/scripts)

add_subdirectory(idl)
add_subdirectory(src)

if(COOP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
# The fuzz targets (COOP_FUZZ), or their replay tests in a normal build.
if(COOP_FUZZ OR COOP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
