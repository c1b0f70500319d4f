# The Python module's tests (pytest, Debian's interpreter: it has numpy): the bindings against
# the C++ programs bit for bit, the exceptions for bad input, the example end to end. The module
# is imported from the build tree (build/lib/python3/dist-packages, the installed layout).
if(NOT TARGET ffrig_python)
  return()
endif()
set(python_env
  "PYTHONPATH=${CMAKE_BINARY_DIR}/${FFRIG_PYTHON_INSTALL_DIR}"
  "FFRIG_BIN=${CMAKE_BINARY_DIR}/bin" "FFRIG_TEST_BIN=${CMAKE_BINARY_DIR}/tests/integration"
  "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "FFRIG_BUILD_DIR=${CMAKE_BINARY_DIR}"
  "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg")
add_test(NAME python.bindings
         COMMAND ${Python3_EXECUTABLE} -m pytest -v -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.bindings PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "${python_env}")
