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
                 --ignore=${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py
                 --ignore=${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_hosts.py
                 ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.bindings PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "${python_env}")
# ffrig-sweep on Dask (minutes: clusters start per test): a local cluster in a network
# namespace of its own (in_netns.sh: its TCP on that loopback only), and the scheduler and two
# workers on hosts of their own (namespaces on a bridge, made and deleted by the test).
add_test(NAME python.sweep
         COMMAND ${PROJECT_SOURCE_DIR}/tests/integration/in_netns.sh ${Python3_EXECUTABLE} -m pytest
                 -v -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep.py)
set_tests_properties(python.sweep PROPERTIES LABELS "study;slow" TIMEOUT 900
                     ENVIRONMENT "${python_env}")
add_test(NAME python.sweep_hosts
         COMMAND ${Python3_EXECUTABLE} -m pytest -v -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_hosts.py)
set_tests_properties(python.sweep_hosts PROPERTIES LABELS "integration;slow" TIMEOUT 900
                     ENVIRONMENT "${python_env}")
