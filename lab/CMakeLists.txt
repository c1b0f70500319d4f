# The lab workflow's small tools (scripts/rig drives them):
#   ffrig-status  listens to the bus: who is alive (heartbeats), channel rates, the last task;
#                 --follow prints one line per task of a running session
#   ffrig-report  a session's report from its folder alone: session.lcmlog and the task files ->
#                 session.json and servo.csv (the figures' data); its logic is ffrig_session_report
#   ffrig-config  a config with its --set overrides, checked as the processes read it: the merged
#                 file (a session's rig.toml) or the values in effect as JSON
#   ffrig-key     a new bus key; re-signs a logged task for a running session (rig replay)
#   ffrig_spycheck.jar  lcm-spy's own window and decoder, asked which channels it decoded
# ffrig_status_node: ffrig-status's listener (status_listener.hpp), unit-tested on memq://.
add_library(ffrig_status_node STATIC status_listener.cpp)
target_include_directories(ffrig_status_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ffrig_status_node PUBLIC ffrig_rig PRIVATE ffrig_records ffrig_warnings)
add_executable(ffrig-status ffrig_status.cpp)
target_link_libraries(ffrig-status PRIVATE ffrig_status_node CLI11::CLI11 ffrig_warnings)
# The session report as a library (the session log reader, the report from its messages), so
# that tests build it from messages without a bus.
add_library(ffrig_session_report src/session_log.cpp src/session_report.cpp
                                 src/feedback_report.cpp src/mimo_session_report.cpp)
target_include_directories(ffrig_session_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffrig_session_report PUBLIC ffrig_rig ffrig_records PRIVATE ffrig_warnings)
add_executable(ffrig-report ffrig_report.cpp)
target_link_libraries(ffrig-report PRIVATE ffrig_session_report CLI11::CLI11 ffrig_warnings)
add_executable(ffrig-config ffrig_config.cpp)
target_link_libraries(ffrig-config PRIVATE ffrig_session_report CLI11::CLI11 ffrig_warnings)
add_executable(ffrig-key ffrig_key.cpp)
target_link_libraries(ffrig-key PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)

if(FFRIG_JAVA)  # required when on (top level), never dropped quietly
  set(spycheck_jar ${CMAKE_CURRENT_BINARY_DIR}/ffrig_spycheck.jar)
  add_custom_command(
    OUTPUT ${spycheck_jar}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spycheck
    COMMAND ${JAVAC} -nowarn -source 8 -target 8 -cp ${LCM_JAR}
            -d ${CMAKE_CURRENT_BINARY_DIR}/spycheck ${CMAKE_CURRENT_SOURCE_DIR}/SpyCheck.java
    COMMAND ${JAR} cf ${spycheck_jar} -C ${CMAKE_CURRENT_BINARY_DIR}/spycheck .
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/SpyCheck.java
    COMMENT "javac: ffrig_spycheck.jar (scripts/rig spy --check)"
    VERBATIM)
  add_custom_target(ffrig_spycheck_jar ALL DEPENDS ${spycheck_jar})
  install(FILES ${spycheck_jar} DESTINATION ${FFRIG_INSTALL_DATADIR} COMPONENT runtime)
endif()
