# The core room: the paper's mathematics. No target here may link Fast DDS.

add_library(coop_math INTERFACE)
target_include_directories(coop_math INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(coop_math INTERFACE Eigen3::Eigen)

# What a user-given value must be, and how a rejected one is told: shared by every room that reads
# a file or a command line, so it links nothing.
add_library(coop_parameter STATIC parameter/rule.cpp)
target_include_directories(coop_parameter PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(coop_parameter PRIVATE coop_warnings)

add_library(coop_model STATIC model/phantom_omni.cpp model/grasp.cpp)
target_link_libraries(coop_model PUBLIC coop_math PRIVATE coop_warnings)

add_library(coop_control STATIC control/communication_graph.cpp control/admittance.cpp
                                control/ntsm.cpp control/agent_controller.cpp
                                control/load_distribution.cpp control/control_law.cpp)
target_link_libraries(coop_control PUBLIC coop_model PRIVATE coop_warnings)

add_library(coop_sim STATIC sim/trajectory.cpp sim/cooperative_plant.cpp sim/contact_mobility.cpp
                            sim/force_profile.cpp)
target_link_libraries(coop_sim PUBLIC coop_model PRIVATE coop_warnings)

add_library(coop_scenario STATIC scenario/yaml_reader.cpp scenario/arm_file.cpp scenario/arm_kind.cpp
                                 scenario/scenario.cpp scenario/schema.cpp
                                 scenario/faults.cpp)
target_link_libraries(coop_scenario PUBLIC coop_parameter coop_control coop_sim yaml-cpp
                                     PRIVATE coop_warnings)

# The run folder's format is declared once, in scripts/run_folder.json, which the Python tools
# read as it is; the C++ side gets it compiled in.
set(coop_run_folder_json ${PROJECT_SOURCE_DIR}/scripts/run_folder.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${coop_run_folder_json})
file(READ ${coop_run_folder_json} COOP_RUN_FOLDER_JSON)
configure_file(run/run_folder_declaration.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/coop/generated/run_folder_declaration.hpp
               @ONLY)

# The in-process runner and its run folder.
add_library(coop_run STATIC run/loop_sides.cpp run/closed_loop.cpp run/run_recorder.cpp
                            run/timeseries_writer.cpp
                            run/run_folder.cpp run/run_scenario.cpp)
target_include_directories(coop_run PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
find_package(Threads REQUIRED)
target_link_libraries(coop_run PUBLIC coop_scenario coop_control coop_sim nlohmann_json::nlohmann_json
                               Threads::Threads
                               PRIVATE coop_warnings)
target_compile_definitions(coop_run PRIVATE COOP_VERSION="${PROJECT_VERSION}")
