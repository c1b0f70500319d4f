# ffrig_core: the paper's mathematics. No I/O, no LCM: the processes and the study are thin
# programs over it.
add_library(ffrig_core
  src/basis.cpp
  src/basis_advice.cpp
  src/closed_loop.cpp
  src/controller.cpp
  src/delta_feedforward.cpp
  src/error_stats.cpp
  src/errors.cpp
  src/instrument_table.cpp
  src/estimator.cpp
  src/feedforward_guard.cpp
  src/filter.cpp
  src/ilc.cpp
  src/instruments.cpp
  src/iv_steps.cpp
  src/loop_analysis.cpp
  src/mimo_axis_controller.cpp
  src/mimo_estimator.cpp
  src/mimo_guard.cpp
  src/mimo_loop.cpp
  src/mimo_loop_inverse.cpp
  src/mimo_plant.cpp
  src/mimo_stage.cpp
  src/mimo_exact_stage.cpp
  src/mimo_rational_columns.cpp
  src/model_set_analysis.cpp
  src/plant.cpp
  src/polynomial.cpp
  src/rational_estimator.cpp
  src/extended_delta.cpp
  src/rational_model_set.cpp
  src/rational_theory.cpp
  src/second_task_noise.cpp
  src/random.cpp
  src/reference.cpp
  src/residual_diagnostics.cpp
  src/residual_whitening.cpp
  src/robust_covariance.cpp
  src/lagged_products.cpp
  src/stop_rule.cpp
  src/theory.cpp
  src/transfer_function.cpp
  src/update_limits.cpp
)
ffrig_public_headers(ffrig_core)
target_link_libraries(ffrig_core PUBLIC Eigen3::Eigen fmt::fmt PRIVATE ffrig_warnings)
# No FMA contraction anywhere in the math: the fast path's SIMD kernels (fastpath/, compiled per
# ISA) must give these scalar kernels' bits on every machine, lane by lane.
target_compile_options(ffrig_core PRIVATE -ffp-contract=off -Wno-psabi)
