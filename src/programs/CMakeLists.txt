# The programs room: main functions and their command lines only.
add_library(coop_cli INTERFACE)
target_include_directories(coop_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coop_cli INTERFACE coop_runtime CLI11::CLI11)
target_compile_definitions(coop_cli INTERFACE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COOP_VERSION="${PROJECT_VERSION}")

add_executable(coop coop.cpp)
target_link_libraries(coop PRIVATE coop_cli coop_warnings)
foreach(program coop_simulator coop_agent coop_recorder)
  add_executable(${program} ${program}.cpp)
  target_link_libraries(${program} PRIVATE coop_cli coop_warnings)
endforeach()

add_executable(coop_bench_pingpong bench/coop_bench_pingpong.cpp)
target_link_libraries(coop_bench_pingpong PRIVATE coop_middleware CLI11::CLI11 coop_warnings)
target_compile_definitions(coop_bench_pingpong PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
