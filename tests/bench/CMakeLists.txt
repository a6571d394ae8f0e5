find_package(Threads REQUIRED)
find_package(benchmark REQUIRED)
add_executable(coop_bench_core bench_core.cpp)
target_link_libraries(coop_bench_core PRIVATE coop_control coop_scenario benchmark::benchmark
                                              coop_warnings)
target_compile_definitions(coop_bench_core PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(coop_bench_machine bench_machine.cpp)
target_link_libraries(coop_bench_machine PRIVATE benchmark::benchmark Threads::Threads coop_warnings)

add_executable(coop_bench_loans bench_loans.cpp)
target_link_libraries(coop_bench_loans PRIVATE coop_middleware coop_idl benchmark::benchmark
                                               coop_warnings)
