add_executable(coop coop.cpp)
target_link_libraries(coop PRIVATE coop_run CLI11::CLI11 coop_warnings)
