# ffrig_fastpath: the speed-up machinery, kept out of core (the paper's mathematics): the
# superposed loop, the batched estimator (SIMD lanes), the SIMD filter lanes and FIR, the
# interleaved closed loops, the SSE2 error statistics. The study and the engine use
# it; core never does. tests/unit/fastpath_test.cpp holds it to core's reference estimator.
add_library(ffrig_fastpath
  src/batched_estimator.cpp
  src/covariance_lanes.cpp
  src/error_stats_fast.cpp
  src/filter_lanes.cpp
  src/fir_kernel.cpp
  src/interleaved_loop.cpp
  src/rational_batched.cpp
  src/residual_lanes.cpp
  src/superposed_loop.cpp
)
ffrig_public_headers(ffrig_fastpath)
target_link_libraries(ffrig_fastpath PUBLIC ffrig_core ffrig_config PRIVATE ffrig_warnings)
# No FMA contraction: the SIMD kernels must give the reference's bits lane by lane.
target_compile_options(ffrig_fastpath PRIVATE -ffp-contract=off -Wno-psabi)
# FFRIG_TARGET_CLONES (src/target_clones.hpp): one clone per ISA of the SIMD kernels.
