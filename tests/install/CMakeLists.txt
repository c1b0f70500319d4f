# Set-up and installation as a user meets them: scripts/setup.sh with packages missing (shims
# on PATH, nothing on this machine changes), and the installed, moved and packaged tree.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME install.setup_installs_missing_packages
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_setup_shims.py)
set_tests_properties(install.setup_installs_missing_packages PROPERTIES LABELS "unit;install"
                     TIMEOUT 120)
add_test(NAME install.installed_tree_runs_and_packages
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_installed_tree.py)
set_tests_properties(install.installed_tree_runs_and_packages PROPERTIES
  LABELS "integration;install;slow" TIMEOUT 900
  ENVIRONMENT "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR};FFRIG_BUILD_DIR=${CMAKE_BINARY_DIR}")
