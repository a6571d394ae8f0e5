# The middleware room: IDL types, QoS, participants, timing. No control law here.
add_library(coop_middleware STATIC profiles.cpp participant.cpp transports.cpp timing.cpp threads.cpp
                                    shared_memory.cpp security.cpp)
target_include_directories(coop_middleware PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(coop_middleware PUBLIC coop_idl coop_parameter ${COOP_FASTDDS} fastcdr
                                             nlohmann_json::nlohmann_json PRIVATE coop_warnings)
