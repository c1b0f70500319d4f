# ffrig_tuner_node: updates from task files or the bus, refusals by name (TunerNode).
add_library(ffrig_tuner_node STATIC tuner_node.cpp live_tasks.cpp mimo_tuner_node.cpp mimo_task.cpp
            mimo_offline.cpp)
target_include_directories(ffrig_tuner_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffrig_tuner_node PUBLIC ffrig_rig PRIVATE ffrig_fastpath ffrig_warnings)
# ffrig-tuner: theta^{j+1} from a logged task (--log), from each task file the logger announces
# (--watch) or from servo samples on the bus (--live).
add_executable(ffrig-tuner ffrig_tuner.cpp)
target_link_libraries(ffrig-tuner PRIVATE ffrig_tuner_node CLI11::CLI11 ffrig_warnings)
