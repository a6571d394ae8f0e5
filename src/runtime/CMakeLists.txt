# The runtime room: joins the core's loop sides to the middleware's topics. Nodes, the codec,
# the lockstep protocol (inboxes, event pump, handshake), real-time scheduling, the launcher.
add_library(coop_runtime STATIC codec.cpp event_pump.cpp handshake.cpp scheduling.cpp
                                simulator_node.cpp agent_node.cpp agent_step.cpp
                                agent_lockstep.cpp agent_realtime.cpp simulator_step.cpp
                                simulator_lockstep.cpp simulator_realtime.cpp recorder_step.cpp
                                recorder_lockstep.cpp recorder_realtime.cpp recorder_node.cpp runtime.cpp
                                launcher.cpp middleware_report.cpp topology.cpp child_process.cpp mode.cpp
                                experiment_file.cpp experiment_values.cpp experiment_targets.cpp
                                experiment_plan.cpp experiment_folder.cpp experiment.cpp)
target_include_directories(coop_runtime PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(coop_runtime PUBLIC coop_run coop_middleware PRIVATE coop_warnings)
