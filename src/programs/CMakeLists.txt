# The programs room: wiring only. The runtime nodes join core sides to middleware topics.
add_library(coop_runtime STATIC runtime/runtime.cpp runtime/simulator_node.cpp
                                 runtime/agent_node.cpp runtime/recorder_node.cpp)
target_include_directories(coop_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime)
target_link_libraries(coop_runtime PUBLIC coop_run coop_middleware PRIVATE coop_warnings)

add_executable(coop coop.cpp)
target_link_libraries(coop PRIVATE coop_run coop_runtime CLI11::CLI11 coop_warnings)
target_compile_definitions(coop_runtime PUBLIC COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(coop_runtime PUBLIC CLI11::CLI11)
foreach(program coop_simulator coop_agent coop_recorder)
  add_executable(${program} ${program}.cpp)
  target_link_libraries(${program} PRIVATE coop_runtime coop_warnings)
endforeach()

add_executable(coop_bench_pingpong bench/coop_bench_pingpong.cpp)
target_link_libraries(coop_bench_pingpong PRIVATE coop_middleware CLI11::CLI11 coop_warnings)
target_compile_definitions(coop_bench_pingpong PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
