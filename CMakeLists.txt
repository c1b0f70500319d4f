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
include(GNUInstallDirs)
# Executables of every subproject land in build/bin/, and what they ship with in build/share/ffrig/:
# the same layout as an installed tree (PREFIX/bin, PREFIX/share/ffrig), so that a program finds
# its data relative to itself in both (config/include/ffrig/install_layout.hpp).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR})
set(FFRIG_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/ffrig)
set(FFRIG_BUILD_DATADIR ${CMAKE_BINARY_DIR}/${FFRIG_INSTALL_DATADIR})
file(RELATIVE_PATH FFRIG_BIN_TO_DATA_DIR ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/ffrig)
# ffrig_ship_data(FILE...): copies shipped data files into build/share/ffrig/ (again whenever
# they change: configure_file makes them configure dependencies).
function(ffrig_ship_data)
  foreach(f ${ARGN})
    get_filename_component(name ${f} NAME)
    configure_file(${f} ${FFRIG_BUILD_DATADIR}/${name} COPYONLY)
  endforeach()
endfunction()
# No absolute source or build path in a binary, debug information included.
add_compile_options(-ffile-prefix-map=${PROJECT_SOURCE_DIR}/=
                    -ffile-prefix-map=${PROJECT_BINARY_DIR}/=)

option(FFRIG_BUILD_TESTS "Build the tests" ON)
option(FFRIG_BUILD_BENCHMARKS "Build the benchmarks" ON)
# lcm-spy's side of the rig (lcmtypes/: ffrig_lcmtypes.jar, lab/: ffrig_spycheck.jar). On, its
# tools are required: a missing one stops the configuration, instead of a build that quietly
# lacks them. Off only for builds that need no Java (the sanitizer and fuzz builds).
option(FFRIG_JAVA "Build the Java message types and the spy check (javac, jar, liblcm-java)" ON)
if(FFRIG_JAVA)
  find_program(JAVAC javac)
  find_program(JAR jar)
  find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
  if(NOT JAVAC OR NOT JAR OR NOT LCM_JAR)
    message(FATAL_ERROR "javac, jar or /usr/share/java/lcm.jar not found (javac: ${JAVAC}, jar: "
                        "${JAR}, lcm.jar: ${LCM_JAR}): install default-jdk-headless and "
                        "liblcm-java (scripts/setup.sh does), or configure with -DFFRIG_JAVA=OFF")
  endif()
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings for our own targets only (third-party headers are included as SYSTEM, and nothing
# third-party is compiled here). FFRIG_WERROR makes them errors: scripts/test.sh (CI) turns it on.
option(FFRIG_WERROR "Treat warnings in ffrig's own targets as errors" OFF)
add_library(ffrig_warnings INTERFACE)
target_compile_options(ffrig_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<BUILD_INTERFACE:$<$<BOOL:${FFRIG_WERROR}>:-Werror>>)

# A library's public headers: the calling folder's include/ in the build tree, the installed
# include folder for users of an installed ffrig.
function(ffrig_public_headers target)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

# The sanitizer builds of CI (scripts/sanitize.sh: build-asan/ with "address,undefined",
# build-tsan/ with "thread"): every target, third-party code in headers included, compiled with
# the sanitizer; a finding aborts the process (-fno-sanitize-recover), never only a message.
set(FFRIG_SANITIZE "" CACHE STRING "Sanitizers for a checking build, e.g. address,undefined or thread")
if(FFRIG_SANITIZE)
  add_compile_options(-fsanitize=${FFRIG_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${FFRIG_SANITIZE})
endif()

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
add_subdirectory(fastpath)
add_subdirectory(engine)

foreach(dir lcmtypes records rig plant_sim controller logger tuner lab view import study bench examples)
  add_subdirectory(${dir})
endforeach()
add_subdirectory(scripts)
# The Python module `ffrig` (pybind11), before packaging/ (its Debian package python3-ffrig).
add_subdirectory(python)
# `cmake --install`, find_package(ffrig) and the Debian package (cpack -G DEB).
add_subdirectory(packaging)

if(FFRIG_FUZZ)
  add_subdirectory(fuzz)
endif()

if(FFRIG_BUILD_TESTS)
  enable_testing()
  # The unit and study test binaries are not in build/bin/: they are told where the data is.
  set(FFRIG_TEST_DATA_ENV "FFRIG_DATA_DIR=${FFRIG_BUILD_DATADIR}")
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
