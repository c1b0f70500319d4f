# The launcher's readers of index.json, controller.json and session.json (scripts/ffrig_rig/
# records.py) against the schemas and the real logger (pytest, Debian's interpreter: it has
# python3-jsonschema; memq:// only: no network, no root).
set(launcher_env "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "FFRIG_BUILD_DIR=${CMAKE_BINARY_DIR}"
    "PYTHONDONTWRITEBYTECODE=1")
add_test(NAME launcher.records
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_records.py)
set_tests_properties(launcher.records PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "${launcher_env}")
