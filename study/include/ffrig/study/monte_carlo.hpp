// The paper's simulation study (Sect. VI) as a Monte Carlo engine over the core: every
// realization of every method is an InProcessSession, with the estimator, the update limits
// and the scheduling the distributed rig runs. The task data come from the superposed loop by
// default (the rig's loop objects run once, noise-free, and the noise response once per
// realization and task; see superposed_loop.hpp), or from the loop objects sample by sample.
// No I/O here; writers live in outputs.hpp.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::study {

/// Where a study's task data come from. Both give the same numbers up to rounding.
enum class LoopSource {
  kSuperposed,  ///< e = e_r(theta) + e_v by superposition (fast; the default)
  kSimulated,   ///< the controller and plant objects sample by sample, as the rig runs them
};

/// What a study runs. The rig itself (plant, Cfb, basis, reference, noise, theta_init, N, seed)
/// comes from a RigConfig.
struct StudySettings {
  std::vector<Method> methods = all_methods();  ///< every instrument of the table
  /// Realizations [begin, end) are run; realization l always gets the noise of
  /// stream_seed(seed, l, task), whatever the slice.
  std::uint64_t realization_begin = 0;
  std::uint64_t realization_end = 200;
  /// Iterations per realization. By default an iteration is one update (m2 then runs two tasks
  /// per iteration); with count_tasks it is one task (m2 then updates every second iteration).
  int iterations = 10;
  bool count_tasks = false;
  /// Worker threads; 0 = all cores. Results do not depend on it.
  int threads = 0;
  LoopSource loop = LoopSource::kSuperposed;
  /// Realizations a worker runs in lockstep, so that their updates are computed as batches
  /// (SIMD lanes); 0 = automatic (4 superposed; 1 simulated, whose loops would outgrow the
  /// cache). Results do not depend on it.
  int lockstep = 0;
  /// Realizations (the first of the range) run again with the per-update model-set diagnostics
  /// on, for the study's warnings (update_warnings.hpp); 0: none. Results do not depend on it.
  int diagnose = 1;
};

/// theta of one realization of one method after one iteration (iteration 0: theta_init).
struct ThetaRow {
  Method method = Method::kProposed;
  std::uint64_t realization = 0;
  int iteration = 0;
  std::int64_t tasks = 0;  ///< tasks run so far by this realization of this method
  int updates = 0;         ///< updates applied so far (theta is theta^updates)
  Eigen::VectorXd theta;
  /// Data-based std of the update that produced theta (Update::std); NaN at iteration 0 or if
  /// the last update failed.
  Eigen::VectorXd data_std;
  bool failed = false;  ///< the update due at this iteration could not be computed or applied
  /// The theta^{j+1} and std of the update due at this iteration when it was computed but not
  /// applied (the guard or [limits] refused it; theta above stays theta^j); empty otherwise.
  /// The study's statistics count it where it landed (refused.csv).
  Eigen::VectorXd refused_theta, refused_std;
  /// The task after which the stop rule found this realization's tuning converged, once it has
  /// (-1 before; kept on every later row).
  std::int64_t converged_after = -1;
};

/// @throws ConfigError for no method or one given twice, no iteration, an empty realization
/// range, a negative thread or lockstep count.
void check_settings(const StudySettings& s);

/// Tasks a method runs and the update each iteration stands for.
int updates_at(const StudySettings& s, Method method, int iteration);
std::int64_t tasks_at(const StudySettings& s, Method method, int iteration);

/// Called after each finished realization with (done, total); from worker threads.
using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

/// Runs the study. Rows are ordered by (method as in settings.methods, realization, iteration)
/// whatever the thread count. @throws ConfigError for an invalid config or settings.
std::vector<ThetaRow> run_study(const RigConfig& rig, const StudySettings& settings,
                                const ProgressFn& progress = {});

/// The rows of one realization, all methods (what a worker computes).
std::vector<ThetaRow> run_realization(const RigConfig& rig, const StudySettings& settings,
                                      std::uint64_t realization);

/// Sorts rows into the canonical order (method order of `methods`, realization, iteration).
void sort_rows(std::vector<ThetaRow>& rows, const std::vector<Method>& methods);

}  // namespace ffrig::study
