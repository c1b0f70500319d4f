# The Python module `ffrig` (pybind11) over the same libraries the programs link: the estimator,
# the in-process session, the study, the config file and the task-log reader. Built for Debian's
# /usr/bin/python3 (the one with numpy), importable from the build tree at
# build/lib/python3/dist-packages (the installed tree's layout, so the module finds
# share/ffrig/paper.toml relative to itself in both) and installed by `cmake --install` into
# PREFIX/lib/python3/dist-packages (Debian's path for packaged modules; component `python`,
# Debian package python3-ffrig).
# Off by default in the sanitizer and fuzz builds (FFRIG_SANITIZE, FFRIG_FUZZ): a module built
# with -fsanitize loads into python only with the sanitizer's runtime preloaded, and those
# builds check the C++ code the module shares with the programs anyway.
if(FFRIG_SANITIZE OR FFRIG_FUZZ)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(FFRIG_BUILD_PYTHON "Build the Python module ffrig (pybind11)" ${python_default})
if(NOT FFRIG_BUILD_PYTHON)
  return()
endif()

# One interpreter for the module and its tests: Debian's, which has numpy (a python3 earlier on
# PATH, e.g. pyenv's, may not). -DPython3_EXECUTABLE=... chooses another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
      "Python the ffrig module is built for and the Python tests run with")
endif()
find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
# pybind11's CMake config uses the Python3 found above (its FindPython mode).
find_package(pybind11 2.6 REQUIRED CONFIG)

set(FFRIG_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "where the Python module is installed, relative to the prefix")
file(RELATIVE_PATH FFRIG_MODULE_TO_DATA_DIR ${CMAKE_INSTALL_PREFIX}/${FFRIG_PYTHON_INSTALL_DIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/ffrig)

pybind11_add_module(ffrig_python MODULE
  src/module.cpp
  src/arrays.cpp
  src/config.cpp
  src/data_dir.cpp
  src/errors.cpp
  src/estimator.cpp
  src/models.cpp
  src/session.cpp
  src/mimo_session.cpp
  src/study.cpp
  src/mimo_study.cpp
  src/sweep.cpp
  src/task_log.cpp
)
set_target_properties(ffrig_python PROPERTIES
  OUTPUT_NAME ffrig
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${FFRIG_PYTHON_INSTALL_DIR})
target_link_libraries(ffrig_python PRIVATE ffrig_study_io ffrig_rig ffrig_warnings)
target_compile_definitions(ffrig_python PRIVATE
  FFRIG_MODULE_TO_DATA_DIR="${FFRIG_MODULE_TO_DATA_DIR}")
# The static libraries inside the module keep their symbols to themselves.
target_link_options(ffrig_python PRIVATE -Wl,--exclude-libs,ALL)
# A shared object needs position-independent code in the static libraries it takes in (the
# same object code the programs link, so the same numbers).
set_target_properties(ffrig_core ffrig_config ffrig_fastpath ffrig_engine ffrig_rig ffrig_study ffrig_study_io
                      ffrig_session_report
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)

# For the Debian package's dependencies (packaging/): this minor version of Python only.
math(EXPR next_minor "${Python3_VERSION_MINOR} + 1")
set_property(GLOBAL PROPERTY FFRIG_PYTHON_VERSION "${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}")
set_property(GLOBAL PROPERTY FFRIG_PYTHON_NEXT_VERSION "${Python3_VERSION_MAJOR}.${next_minor}")

# ffrig-sweep's engine (python/ffrig_sweep/, Dask distributed) beside the module, so that
# ffrig.sweep imports it, and its program in bin/ (it finds the package at
# ../lib/python3/dist-packages in the build tree and in an installed tree).
file(GLOB ffrig_sweep_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ffrig_sweep/*.py)
foreach(f ${ffrig_sweep_sources})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/${FFRIG_PYTHON_INSTALL_DIR}/ffrig_sweep/${name} COPYONLY)
endforeach()
configure_file(ffrig-sweep ${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}/ffrig-sweep COPYONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
               WORLD_READ WORLD_EXECUTE)
install(DIRECTORY ffrig_sweep DESTINATION ${FFRIG_PYTHON_INSTALL_DIR} COMPONENT python
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(PROGRAMS ffrig-sweep DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT python)
install(TARGETS ffrig_python LIBRARY DESTINATION ${FFRIG_PYTHON_INSTALL_DIR} COMPONENT python)
