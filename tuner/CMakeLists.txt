# ffrig-tuner: theta^{j+1} from a logged task (--log), from each task file the logger announces
# (--watch) or from servo samples on the bus (--live).
add_executable(ffrig-tuner ffrig_tuner.cpp)
target_link_libraries(ffrig-tuner PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)
