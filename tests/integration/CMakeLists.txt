# Integration tests: the real executables on a real LCM bus, each test in its own network
# namespace (in_netns.sh), so that they run in parallel and need no host set-up.
find_package(Python3 REQUIRED COMPONENTS Interpreter)

add_executable(inprocess_thetas inprocess_thetas.cpp)
target_link_libraries(inprocess_thetas PRIVATE ffrig_engine ffrig_config nlohmann_json::nlohmann_json ffrig_warnings)
add_executable(rig_probe rig_probe.cpp)
target_link_libraries(rig_probe PRIVATE ffrig_rig ffrig_warnings)
add_executable(rig_attacker rig_attacker.cpp)
target_link_libraries(rig_attacker PRIVATE ffrig_rig ffrig_warnings)
add_executable(servo_late_count servo_late_count.cpp)
target_link_libraries(servo_late_count PRIVATE ffrig_lcmtypes ffrig_warnings)
add_executable(direct_channel_probe direct_channel_probe.cpp)
target_link_libraries(direct_channel_probe PRIVATE ffrig_rig ffrig_warnings)
add_executable(announce_task_file announce_task_file.cpp)
target_link_libraries(announce_task_file PRIVATE ffrig_rig ffrig_warnings)
target_include_directories(announce_task_file PRIVATE ${PROJECT_SOURCE_DIR}/tests/rig_unit)
# Test tools stay out of build/bin/ (that holds the rig's programs).
set_target_properties(inprocess_thetas rig_probe rig_attacker servo_late_count announce_task_file
                      direct_channel_probe PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

set(netns ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh)
set(env "FFRIG_BIN=${CMAKE_BINARY_DIR}/bin" "FFRIG_TEST_BIN=${CMAKE_CURRENT_BINARY_DIR}"
        "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")

# name, labels, timeout [s], script and arguments
function(ffrig_integration_test name labels timeout)
  # A sanitizer build (scripts/sanitize.sh) runs everything several times slower (TSan ~5-15x).
  if(FFRIG_SANITIZE)
    math(EXPR timeout "${timeout} * 4")
  endif()
  add_test(NAME integration.${name}
           COMMAND ${netns} ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${ARGN})
  set_tests_properties(integration.${name} PROPERTIES LABELS "${labels}" TIMEOUT ${timeout}
                       ENVIRONMENT "${env}")
endfunction()

foreach(method prop m1 m2)
  ffrig_integration_test(lockstep_equals_inprocess_${method} "integration;slow" 120
                         test_lockstep_equals_inprocess.py ${method})
endforeach()
ffrig_integration_test(mimo_lockstep_equals_inprocess "integration;slow" 300
                       test_mimo_lockstep.py examples/gantry/gantry.toml 4)
ffrig_integration_test(mimo3_lockstep_equals_inprocess "integration;slow" 300
                       test_mimo_lockstep.py tests/gantry/gantry3.toml 3)
ffrig_integration_test(mimo_realtime_equals_inprocess "integration;slow" 300
                       test_mimo_lockstep.py examples/gantry/gantry.toml 3 realtime)
# Faults and attacks on axis y's bus (lost servo blocks, an older task's u(0), forged thetas).
ffrig_integration_test(direct_channel "integration" 60 test_direct_channel.py)
ffrig_integration_test(mimo_faults_one_axis "integration;slow" 300 test_mimo_faults.py)
foreach(clock lockstep realtime)
  ffrig_integration_test(mimo_plant_faults_${clock} "integration;slow" 300
                         test_mimo_plant_faults.py ${clock})
endforeach()
# A controller of one axis, or the plant, killed mid-task and restarted: the stated outcome.
foreach(case controller plant)
  ffrig_integration_test(mimo_restart_${case} "integration;slow" 300 test_mimo_restart.py ${case})
endforeach()
# The coupling entries switched off: the rig's verdict (session.json too) is ffrig-session's.
ffrig_integration_test(mimo_uncoupled_verdict_equals_inprocess "integration;slow" 300
                       test_mimo_lockstep.py examples/gantry/gantry.toml 3 lockstep uncoupled)
# ffrig-tuner --live: each axis's task from the servo samples on its bus, the same bits.
ffrig_integration_test(mimo_tuner_live_equals_inprocess "integration;slow" 300
                       test_mimo_lockstep.py examples/gantry/gantry.toml 3 lockstep live)
# scripts/bench_rig.sh's 6-axis stage and session (scripts/bench_mimo.py) held to ffrig-session.
ffrig_integration_test(mimo6_bench_lockstep_equals_inprocess "integration;slow" 300
                       test_bench_mimo.py)
# A rational entry (x <- x B/A) beside polynomial and coupling entries.
ffrig_integration_test(mimo_rational_lockstep_equals_inprocess "integration;slow" 300
                       test_mimo_lockstep.py tests/gantry/two_mass_gantry.toml 3)
ffrig_integration_test(rational_lockstep_equals_inprocess "integration;slow" 240
                       test_rational_lockstep.py)
ffrig_integration_test(tuner_log_live_watch_agree "integration;slow" 120 test_tuner_sources.py)
ffrig_integration_test(tuner_log_live_watch_agree_rational "integration;slow" 180
                       test_tuner_sources.py rational)
ffrig_integration_test(realtime_equals_inprocess "integration" 90 test_realtime.py)
ffrig_integration_test(realtime_late_and_lost_messages "integration" 90 test_realtime_faults.py)
ffrig_integration_test(controller_rejects_bad_theta "integration" 60 test_bad_theta.py)
ffrig_integration_test(plant_killed_mid_task "integration" 60 test_plant_killed.py)
ffrig_integration_test(tuner_refuses_bad_logs "integration" 60 test_tuner_refuses.py)
ffrig_integration_test(startup_errors "integration" 30 test_startup_errors.py)
ffrig_integration_test(attacks_change_nothing "integration" 120 test_attacks.py)
ffrig_integration_test(forged_fragments_cost_nothing "integration" 90 test_forged_fragments.py)
# The fault suite (issue 13): one fault per case, each in its own namespace.
foreach(case loss0.1 loss1 dup1 full_disk)
  ffrig_integration_test(faults_${case} "integration" 90 test_faults.py ${case})
endforeach()
foreach(case loss10 kill_logger kill_controller)
  ffrig_integration_test(faults_${case} "integration;slow" 150 test_faults.py ${case})
endforeach()
ffrig_integration_test(tuner_confined_to_session "integration" 60 test_tuner_confined.py)
# Issue 26: ffrig-session on the multi-axis configs (examples/gantry, tests/gantry).
ffrig_integration_test(gantry_session "integration" 120 test_gantry_session.py)
# Issue 32: repairs that outlast end_resend_after leave files the tuner takes; paths that are
# not regular files are refused at once; the launcher without root offers the host bus.
foreach(case servo_loss40 logger_stop logger_stop_lossy)
  ffrig_integration_test(repair_order_${case} "integration;slow" 240 test_repair_order.py ${case})
endforeach()
ffrig_integration_test(paths_not_regular "integration" 60 test_paths_not_regular.py)
ffrig_integration_test(rig_without_root "integration;lab" 180 test_rig_without_root.py)
ffrig_integration_test(loop_allocations_counted "integration" 60 test_loop_allocations.py)
ffrig_integration_test(lcm_pingpong_quiet "integration" 60 test_lcm_pingpong.py)
# The subset the sanitizer builds run (label `sanitize`, scripts/sanitize.sh), chosen to cover
# every process and its threads (LCM receive, heartbeat, the realtime loop) in both clocks, and
# every hostile-input path, within CI's time: a realtime session with a stall (late samples,
# catch-up), a lockstep session against the in-process engine, the loop's heap count under the
# sanitizer's hooks, bad theta into the controller, bad logs into the tuner, the attack suite.
# Left out: the other fault cases and sources (the same code paths again, and minutes long).
foreach(name realtime_equals_inprocess lockstep_equals_inprocess_prop loop_allocations_counted
        controller_rejects_bad_theta tuner_refuses_bad_logs attacks_change_nothing)
  set_property(TEST integration.${name} APPEND PROPERTY LABELS sanitize)
endforeach()

# The lab workflow (scripts/rig): outside in_netns.sh, since the launcher makes its own network
# namespaces (unique names per test, so they too run in parallel). Needs root for `ip netns`.
set(lab_env ${env} "FFRIG_BUILD_DIR=${CMAKE_BINARY_DIR}")
function(ffrig_lab_test name labels timeout)
  add_test(NAME integration.${name}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${ARGN})
  set_tests_properties(integration.${name} PROPERTIES LABELS "${labels}" TIMEOUT ${timeout}
                       ENVIRONMENT "${lab_env}")
endfunction()
ffrig_lab_test(rig_demo_end_to_end "integration;lab" 180 test_rig_demo.py)
ffrig_lab_test(rig_demo_evaluate_on_frozen "integration;lab" 240 test_rig_evaluate_on.py)
ffrig_lab_test(rig_stops_everything "integration;lab" 150 test_rig_stops_everything.py)
ffrig_lab_test(rig_replay_live_equals_offline "integration;lab" 120 test_rig_replay_live.py)
ffrig_lab_test(rig_multihost_equals_single_host "integration;lab;slow" 240 test_rig_multihost.py)
# Issue 26: the gantry through scripts/rig demo, on one host and each axis's controller on its own.
ffrig_lab_test(mimo_demo_hosts_equal_single_host "integration;lab;slow" 300 test_mimo_demo_hosts.py)
# ... and the one-axis rig's tools on it: status a line per axis, the figures a panel per axis and
# per coupling entry, a view per axis, replay onto each axis's bus (the same theta, bit for bit).
ffrig_lab_test(mimo_rig_status_report_view_replay "integration;lab;slow" 300 test_mimo_rig_tools.py)
ffrig_lab_test(rig_spy_decodes_every_channel "integration;lab" 120 test_rig_spy.py)
# The JVM's start-up starves the other rigs on 2 cores (their loggers then lose samples): alone.
set_tests_properties(integration.rig_spy_decodes_every_channel PROPERTIES RUN_SERIAL TRUE)
# Issue 27: ffrig-view's page in headless Chromium (selenium), alone for the same reason.
ffrig_lab_test(rig_view_in_a_browser "integration;lab;slow" 240 test_rig_view.py)
set_tests_properties(integration.rig_view_in_a_browser PROPERTIES RUN_SERIAL TRUE)
# Issue 17: config mistakes named at the user's file and line; the 3-parameter own stage through
# the rig and the study, and failed updates in the last line and exit code.
ffrig_lab_test(rig_config_errors_named_at_the_users_line "integration;lab" 90 test_rig_config_errors.py)
ffrig_lab_test(own_stage_through_rig_and_study "integration;lab" 240 test_own_stage.py)
# Issue 25: a two-mass stage with the rational basis B/A through the rig: converges to lambda,
# theta0 within its intervals, the in-process engine's theta sequence bit for bit.
ffrig_lab_test(two_mass_rational_through_rig "integration;lab" 300 test_two_mass_rational.py)
# ... and in the realtime clock and on several hosts, a third stage (the paper's loop).
ffrig_lab_test(two_mass_rational_realtime "integration;lab" 300
               test_two_mass_rational_clocks.py realtime)
ffrig_lab_test(two_mass_rational_hosts "integration;lab;slow" 300
               test_two_mass_rational_clocks.py hosts)
# Issue 29: examples/stage_bridge as its run.sh runs it, against the rig: it tunes.
ffrig_lab_test(stage_bridge_example_tunes "integration;lab" 180 test_stage_bridge.py)
# Issue 29, a newcomer's first hour: --help of every program and launcher command; the bus key
# found where the launcher made it; a finished session's status; spy without a display; m2's
# reason; an own stage with a parameter at 0 and no [limits] through the rig and ffrig-session.
ffrig_lab_test(every_help_works "integration" 120 test_every_help.py)
ffrig_lab_test(first_hour_key_status_spy "integration;lab" 240 test_first_hour.py)
ffrig_lab_test(own_stage_zero_parameter_no_limits "integration;lab" 240 test_own_stage_zero.py)
# Issue 32, item 3: a config nested ~31,000 levels deep (file or --set) is refused by every
# program that reads one, naming file and line, instead of crashing it.
ffrig_lab_test(config_depth_refused_everywhere "integration;lab" 120 test_config_depth.py)
# Issue 27, part 3: a session exported with ffrig-export --mcap, read back by @mcap/core.
ffrig_lab_test(export_mcap_read_back "integration;lab" 180 test_export_mcap.py)
