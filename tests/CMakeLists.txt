include(GoogleTest)

# Fast unit tests of the math: one executable, one <unit>_test.cpp per unit.
file(GLOB FFRIG_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
if(FFRIG_UNIT_TESTS)  # none yet on a branch without tests/unit/
  add_executable(ffrig_unit_tests ${FFRIG_UNIT_TESTS})
  target_link_libraries(ffrig_unit_tests PRIVATE ffrig_core ffrig_config GTest::gtest_main ffrig_warnings)
  target_compile_definitions(ffrig_unit_tests PRIVATE FFRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(ffrig_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

endif()
# Unit tests of the rig's adapter library (bounded decoding, the task-log reader, confined file
# access): no network; one binary with a counting operator new (allocated_bytes.cpp).
file(GLOB FFRIG_RIG_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/rig_unit/*_test.cpp)
if(FFRIG_RIG_UNIT_TESTS AND TARGET ffrig_rig)
  add_executable(ffrig_rig_unit_tests ${FFRIG_RIG_UNIT_TESTS} rig_unit/allocated_bytes.cpp)
  target_link_libraries(ffrig_rig_unit_tests PRIVATE ffrig_rig GTest::gtest_main ffrig_warnings)
  gtest_discover_tests(ffrig_rig_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/study/CMakeLists.txt)
  add_subdirectory(study)
endif()
