# The checks of the checkout itself: scripts/test.sh fails on format and lint errors
# (scripts/lint.sh, on a scratch checkout), and every library unit has a test named after it.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lint.test_sh_fails_on_format_and_lint
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_lint.py ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.test_sh_fails_on_format_and_lint PROPERTIES LABELS unit TIMEOUT 300)
# Every library source has a test named after its unit, or an entry in test_names.py's
# commented allow-list (which cannot go stale).
add_test(NAME lint.every_unit_has_its_test
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_names.py ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.every_unit_has_its_test PROPERTIES LABELS unit TIMEOUT 60)
