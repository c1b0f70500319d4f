# ffrig-plant: the emulated stage (the "true unknown system" with its noise) on the bus.
add_executable(ffrig-plant ffrig_plant.cpp)
target_link_libraries(ffrig-plant PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)
