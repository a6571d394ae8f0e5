# The programs room: main functions and their command lines only.
add_library(coop_cli INTERFACE)
target_include_directories(coop_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(coop_cli INTERFACE coop_runtime CLI11::CLI11)
# An installed coop finds its files from where it runs (data_dir.hpp): the data folder relative
# to the program folder, the same under any --prefix.
file(RELATIVE_PATH coop_data_from_bin ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
     ${CMAKE_INSTALL_PREFIX}/${COOP_INSTALL_DATADIR})
target_compile_definitions(coop_cli INTERFACE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COOP_DATA_DIR_FROM_BIN="${coop_data_from_bin}"
                                             COOP_VERSION="${PROJECT_VERSION}")

add_executable(coop coop.cpp)
target_link_libraries(coop PRIVATE coop_cli coop_warnings)
foreach(program coop_simulator coop_agent coop_recorder)
  add_executable(${program} ${program}.cpp)
  target_link_libraries(${program} PRIVATE coop_cli coop_warnings)
endforeach()
# The launcher starts the node programs from coop's own folder.
install(TARGETS coop coop_simulator coop_agent coop_recorder
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(coop_bench_pingpong bench/coop_bench_pingpong.cpp)
target_link_libraries(coop_bench_pingpong PRIVATE coop_middleware CLI11::CLI11 coop_warnings)
target_compile_definitions(coop_bench_pingpong PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
