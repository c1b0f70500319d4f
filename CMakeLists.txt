cmake_minimum_required(VERSION 3.16)
project(ffrig VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# -O3 rather than CMake's -O2 for the optimised builds: the loop and estimator kernels vectorise
# (~1.2x on the full study, the same bits: no fast-math, no reassociation).
foreach(flags CMAKE_CXX_FLAGS_RELWITHDEBINFO CMAKE_CXX_FLAGS_RELEASE)
  string(REPLACE "-O2" "-O3" ${flags} "${${flags}}")
endforeach()
# Executables of every subproject land in build/bin/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FFRIG_BUILD_TESTS "Build the tests" ON)
option(FFRIG_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings for our own targets only.
add_library(ffrig_warnings INTERFACE)
target_compile_options(ffrig_warnings INTERFACE -Wall -Wextra -Wpedantic)

# The fuzz targets (fuzz/, run by scripts/fuzz.sh): a separate build with clang, every library
# under ASan and UBSan, only the libraries the targets need.
option(FFRIG_FUZZ "Build the libFuzzer targets (clang; a build of its own)" OFF)
if(FFRIG_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(core)
add_subdirectory(config)
add_subdirectory(engine)

# Subsystems added by later issues; each folder brings its own CMakeLists.txt.
foreach(dir lcmtypes rig plant_sim controller logger tuner lab study bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(FFRIG_FUZZ)
  add_subdirectory(fuzz)
endif()

if(FFRIG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
