# The checks of the checkout itself: scripts/test.sh fails on format and lint errors
# (scripts/lint.sh, on a scratch checkout).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME lint.test_sh_fails_on_format_and_lint
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_lint.py ${PROJECT_SOURCE_DIR})
set_tests_properties(lint.test_sh_fails_on_format_and_lint PROPERTIES LABELS unit TIMEOUT 300)
