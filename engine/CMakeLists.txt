# ffrig_engine: the in-process engine, a tuning session task after task (session.hpp); the
# distributed rig runs the same pieces in separate processes and gives the same numbers.
add_library(ffrig_engine src/session.cpp src/reference_evaluation.cpp src/mimo_session.cpp)
ffrig_public_headers(ffrig_engine)
target_link_libraries(ffrig_engine PUBLIC ffrig_fastpath ffrig_config PRIVATE ffrig_warnings)
target_compile_options(ffrig_engine PRIVATE -ffp-contract=off)

# ffrig-session: a tuning session run in-process (the same objects the distributed rig runs).
add_executable(ffrig-session ffrig_session.cpp mimo_transcript.cpp)
target_link_libraries(ffrig-session PRIVATE ffrig_engine ffrig_config ffrig_records CLI11::CLI11
                      ffrig_warnings)
