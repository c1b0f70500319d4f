# ffrig-controller: the session over the bus (lockstep or realtime clock).
add_executable(ffrig-controller ffrig_controller.cpp controller_node.cpp task_repair.cpp
               alloc_counter.cpp)
target_link_libraries(ffrig-controller PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)
