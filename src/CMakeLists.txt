add_subdirectory(core)
add_subdirectory(middleware)
add_subdirectory(runtime)
add_subdirectory(programs)
