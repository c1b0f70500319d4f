# The lab workflow's small tools (scripts/rig drives them):
#   ffrig-status  listens to the bus: who is alive (heartbeats), channel rates, the last task;
#                 --follow prints one line per task of a running session
#   ffrig-report  a session folder's task logs -> per-task servo error statistics (JSON) and the
#                 samples as CSV for the session plots
#   ffrig-key     a new bus key; re-signs a logged task for a running session (rig replay)
#   ffrig_spycheck.jar  lcm-spy's own window and decoder, asked which channels it decoded
add_executable(ffrig-status ffrig_status.cpp)
target_link_libraries(ffrig-status PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)
add_executable(ffrig-report ffrig_report.cpp)
target_link_libraries(ffrig-report PRIVATE ffrig_rig CLI11::CLI11 ffrig_warnings)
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
