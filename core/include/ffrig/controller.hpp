// The two-degree-of-freedom controller of the paper's Fig. 1: u = Cff(theta) r + Cfb e,
// e = r - y. Per sample, control() gives u(k) before y(k) is known (Cfb is strictly proper), and
// measure(y(k)) closes the sample. The same object runs in the in-process engine and in
// ffrig-controller; everything it needs is allocated in the constructor.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/delta_feedforward.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// Everything the controller produced and saw in one sample (one servo-sample message).
struct ServoSample {
  long k = 0;         ///< sample index within the task
  double r = 0.0;     ///< [m] reference
  double u_ff = 0.0;  ///< [N] feedforward Cff r
  double u_fb = 0.0;  ///< [N] feedback Cfb e
  double u = 0.0;     ///< [N] u_ff + u_fb
  double y = 0.0;     ///< [m] measured output
  double e = 0.0;     ///< [m] servo error r - y
};

class FeedbackFeedforwardController {
 public:
  /// @param reference r(k) for one task, k = 0..N-1 (copied)
  /// @throws ConfigError if Cfb is not strictly proper (u(k) must not need y(k))
  FeedbackFeedforwardController(const TransferFunction& feedback, const Basis& basis,
                                std::vector<double> reference);

  /// Starts a task with Cff(theta) from rest. Allocation-free (theta must have basis size).
  /// @throws UnstableFilterError (naming the largest root of A) for a rational theta whose A(theta)
  ///         has a root on or outside the unit circle: such a Cff is never applied.
  void begin_task(const Eigen::VectorXd& theta);
  /// u(k) for the current sample. Call once per sample, then measure(). Allocation-free.
  double control();
  /// Closes the current sample with the measured y(k). Allocation-free.
  void measure(double y);

  /// The sample closed by the last measure() (k is its index).
  const ServoSample& last() const { return last_; }
  /// Index of the sample control() will produce next.
  long next_sample() const { return k_; }
  std::size_t samples_per_task() const { return reference_.size(); }
  bool task_done() const { return static_cast<std::size_t>(k_) >= reference_.size(); }
  const std::vector<double>& reference() const { return reference_; }
  const Eigen::VectorXd& theta() const { return theta_; }
  const Basis& basis() const { return basis_; }

 private:
  Basis basis_;
  std::vector<double> reference_;
  Filter feedback_;
  Filter feedforward_;
  // A rational Cff = B/A runs in the delta operator in long double (delta_feedforward.hpp), u_ff
  // rounded to double once. A polynomial Cff stays as it was.
  DeltaFeedforward rational_feedforward_;
  std::vector<double> cff_;      // scratch for the coefficients of Cff(theta) (B), sized once
  std::vector<double> cff_den_;  // A(theta) of a rational basis, sized once
  Eigen::VectorXd theta_;
  ServoSample pending_;
  ServoSample last_;
  long k_ = 0;
};

}  // namespace ffrig
