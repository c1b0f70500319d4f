# The examples, built in this tree as well so that their tests run them (a lab builds
# examples/stage_bridge on its own against the installed package: its CMakeLists.txt there).
# stage-bridge goes to build/examples/, not build/bin/ (that holds the rig's programs).
add_executable(stage-bridge stage_bridge/stage_bridge.cpp)
target_link_libraries(stage-bridge PRIVATE ffrig_rig ffrig_warnings)
set_target_properties(stage-bridge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples)
