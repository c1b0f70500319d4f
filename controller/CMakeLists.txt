# ffrig_controller_node: the controller's session over a bus. ControllerNode wires its parts:
# the task loop (lockstep or realtime), the servo blocks, the peers' heartbeats, the mid-task
# inbox, the repairs, the theta intake (update decisions, no-theta policies) and the session
# summary (resume). The executable is a thin adapter over it; tests/node_unit runs it on LCM's
# memq:// provider, tests/unit/controller_* test the parts.
# alloc_counter.cpp replaces the global operator new (counted per thread only while a task
# runs): it belongs to the node, whose task ends report the loop's allocations.
add_library(ffrig_controller_node STATIC controller_node.cpp mid_task_inbox.cpp peer_watch.cpp
            servo_blocks.cpp session_summary.cpp task_loop.cpp task_repair.cpp theta_intake.cpp
            alloc_counter.cpp)
target_include_directories(ffrig_controller_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffrig_controller_node PUBLIC ffrig_rig ffrig_records PRIVATE ffrig_warnings)

# ffrig-controller: the session over the bus (lockstep or realtime clock).
add_executable(ffrig-controller ffrig_controller.cpp)
target_link_libraries(ffrig-controller PRIVATE ffrig_controller_node CLI11::CLI11 ffrig_warnings)
