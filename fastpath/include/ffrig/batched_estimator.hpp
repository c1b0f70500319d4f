// The fast path of the estimator: updates of many tasks at once (the realizations of a Monte
// Carlo study in lockstep), their filter passes side by side in SIMD lanes, signals that depend
// only on the reference cached across calls, the sums of (4) in SIMD. Lane i gives bit for bit
// what core's reference estimator (ffrig/estimator.hpp, estimate_update) gives for request i
// alone: the same filters, the same order of every sum (interleaved_sum), the same small-matrix
// solve (solve_iv_from_sums). tests/unit/fastpath_test.cpp checks this on every instrument of
// the table.
#pragma once

#include <cstdint>
#include <exception>
#include <optional>
#include <vector>

#include "ffrig/estimator.hpp"

namespace ffrig {

/// Sums over the samples of products of two columns whose contents stay as they are while it
/// lives (a lane's phi and e over the bootstrap's solves, a cached instrument over the calls),
/// each formed once: the same bits as forming it again (a pair's sum does not depend on the
/// others formed beside it).
struct KnownSums {
  std::vector<const double*> stable;  // the columns it may hold products of
  std::vector<const double*> a, b;    // pair i: a[i] <= b[i]
  std::vector<double> sum;
  void reset() {
    stable.clear();
    a.clear();
    b.clear();
    sum.clear();
  }
};

/// What estimate_updates may keep between calls: the signals that depend on the reference and
/// the loop model only (Psi r for `m1` and the excitation check, Psi S P r for `opt`), one entry
/// per distinct reference of the last call, recomputed whenever r (compared sample by sample)
/// or the model (compared coefficient by coefficient) differs from the cached ones. Not
/// thread-safe: one per session or per batch of sessions.
class EstimatorCache {
 public:
  EstimatorCache() = default;

 private:
  friend struct EstimatorCacheAccess;
  struct Entry {
    std::vector<double> r;
    std::uint64_t r_id = 0;  // UpdateRequest::shared_r_id of the reference r is (0: none)
    Eigen::MatrixXd psi_r;
    Eigen::VectorXd psi_r_rms;
    Eigen::MatrixXd optimal;             // Psi S P r, empty until `opt` asks for it
    KnownSums psi_r_sums, optimal_sums;  // of their own columns (z^T z of `m1`, `opt`)
  };
  std::vector<double> key_;      // model coefficients the entries were computed with
  std::vector<double> scratch_;  // the model's key of the current call (no allocation)
  std::vector<Entry> entries_;
};

/// One update of a batch: the task and, for an instrument of two tasks (`m2`), the second task
/// run with the same theta. The pointers must stay valid during the call.
struct UpdateRequest {
  const TaskData* task = nullptr;
  const TaskData* second = nullptr;
  /// The caller has seen every sample of r, y and e of the task(s) finite (the superposed loop
  /// does while it writes them): the validation skips its pass over them.
  bool finite = false;
  /// A vector equal to task->r that stays valid during the call and that other requests may
  /// share (the superposed loop's reference): requests with the same one are matched to their
  /// cached instruments by the pointer, without comparing the samples. nullptr: task->r.
  const std::vector<double>* shared_r = nullptr;
  /// Nonzero: shared_r is the reference of the SuperposedLoop with this id (SuperposedLoop::id(),
  /// distinct for every loop of the process), whose values never change, and a second task's r
  /// holds it too. The cache then finds its entry by the id from call to call, and the two tasks'
  /// r are not compared: neither reads a sample.
  std::uint64_t shared_r_id = 0;
};
/// The outcome of one request: exactly one of `update` and `error` is set; `error` holds the
/// typed exception estimate_update would have thrown for that request alone.
struct UpdateAttempt {
  std::optional<Update> update;
  std::exception_ptr error;
};

/// Everything of the model an update depends on besides the task data, as numbers, appended to
/// `key` (allocation-free once `key` has grown).
void append_model_key(const LoopModel& model, std::vector<double>& key);
/// The model and the estimator settings as numbers: tasks whose keys are equal can share one
/// estimate_updates batch.
std::vector<double> estimation_key(const LoopModel& model, const EstimatorConfig& config);

/// Updates of several independent tasks with the same model and estimator config; lane i's
/// result is bit for bit estimate_update's for request i alone. An error in one lane (bad data,
/// unstable filter, ill-conditioned) is that lane's error only. The filter passes of all lanes
/// (and, inside a lane, phi's and the first `prop` instrument's, or `m2`'s two y's) run side by
/// side in SIMD lanes; `prop` lanes that settle early drop out of the later bootstrap steps, so
/// each stops exactly where it would alone. An instrument of the table without a fast kernel
/// here is formed by its table function, lane by lane. `out` must hold `count` entries; it is
/// overwritten. Throws nothing but std::bad_alloc.
void estimate_updates(const LoopModel& model, const EstimatorConfig& config,
                      const UpdateRequest* requests, std::size_t count, EstimatorCache& cache,
                      UpdateAttempt* out);

/// estimate_updates with one request, reusing what `cache` holds (the reference's bits).
/// @throws what estimate_update throws.
Update estimate_update_fast(const LoopModel& model, const EstimatorConfig& config,
                            const TaskData& task, const TaskData* second, EstimatorCache& cache);

}  // namespace ffrig
