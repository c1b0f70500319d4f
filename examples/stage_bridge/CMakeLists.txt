# A lab's own program against an installed ffrig: a bridge between the rig's bus and a stage.
#   cmake -S examples/stage_bridge -B build-bridge -DCMAKE_PREFIX_PATH=/usr   (or your prefix)
#   cmake --build build-bridge
# Run a session with it (from the checkout, where the build tree builds it too, into
# build/examples/): examples/stage_bridge/run.sh [--tasks N]; by hand, on a session's rig.toml:
#   stage-bridge --config SESSION/rig.toml [--ready-file PATH]
cmake_minimum_required(VERSION 3.16)
project(stage_bridge LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ffrig 0.1 REQUIRED)
add_executable(stage-bridge stage_bridge.cpp)
target_link_libraries(stage-bridge PRIVATE ffrig::ffrig_rig)
