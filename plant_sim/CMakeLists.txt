# ffrig_plant_node: the emulated stage on a bus (PlantNode), unit-tested on memq://.
add_library(ffrig_plant_node STATIC plant_node.cpp mimo_plant_node.cpp)
target_include_directories(ffrig_plant_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffrig_plant_node PUBLIC ffrig_rig PRIVATE ffrig_warnings)
# ffrig-plant: the emulated stage (the "true unknown system" with its noise) on the bus.
add_executable(ffrig-plant ffrig_plant.cpp)
target_link_libraries(ffrig-plant PRIVATE ffrig_plant_node CLI11::CLI11 ffrig_warnings)
