// Running a TransferFunction on data: a per-sample stepper for the control loop and
// whole-signal filtering for the estimators. For each precision both run the same inline kernel
// (direct form II transposed), so they give the same numbers to the last bit.
//
// Two precisions. The closed loop (controller and plant, sample by sample, in the engine and in
// the distributed rig alike) runs in double: its filters are well conditioned (the plant's
// double pole at z = 1 is realised by exact integrators, see PlantRealization). The filters of
// the estimators have clustered poles next to z = 1 (the roots of Nc + Dc F_theta), and a
// direct-form realisation of them in double loses about nine digits: one noise-free update
// then misses theta_s by ~1e-6 relative. ExtendedFilter and filter_signal_extended_into compute
// in long double (x87 extended, 64-bit mantissa, on x86-64): ~1e-9. Inputs and outputs stay
// double.
#pragma once

#include <cstddef>
#include <vector>

#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// Per-sample filter computing in Real. All memory is taken in the constructor; step(),
/// peek(), reset() and set_numerator() never allocate and are real-time safe.
template <typename RealT>
class BasicFilter {
 public:
  using Real = RealT;
  explicit BasicFilter(const TransferFunction& g);

  /// y(k) = G x(k); advances the state by one sample.
  double step(double input) { return static_cast<double>(step_real(input)); }
  /// step() with input and output in Real: a chain of extended filters (the rational plant's
  /// rest and integrators) then rounds to double once, at its end.
  Real step_real(Real x) {
    const std::size_t n = state_.size();
    const double* b = b_.data();
    const double* a = a_.data();
    Real* s = state_.data();
    const Real y = b[0] * x + (n ? s[0] : Real(0));
    for (std::size_t i = 0; i + 1 < n; ++i) s[i] = b[i + 1] * x - a[i + 1] * y + s[i + 1];
    if (n) s[n - 1] = b[n] * x - a[n] * y;
    return y;
  }
  /// The part of the next output that does not depend on the next input. For a strictly proper
  /// filter this is the next output itself (used where y(k) is needed before x(k) is known).
  double peek() const { return state_.empty() ? 0.0 : static_cast<double>(state_[0]); }
  /// Back to rest (zero initial conditions).
  void reset();
  /// Replaces the numerator of a FIR filter (denominator 1) with one of no larger degree,
  /// without allocating; used to apply a new theta to Cff. The state is kept.
  /// @throws ConfigError if the filter is not FIR or the numerator is too long.
  void set_fir_numerator(const Polynomial& num) { set_fir_numerator(num.coefficients()); }
  void set_fir_numerator(const std::vector<double>& num);
  /// Replaces numerator and denominator (den[0] must be 1) with ones of no larger degree than
  /// the filter's order, without allocating; used to apply a new theta to a rational Cff.
  /// The state is kept. @throws ConfigError if den[0] != 1 or either does not fit.
  void set_coefficients(const std::vector<double>& num, const std::vector<double>& den);

  int order() const { return static_cast<int>(state_.size()); }
  /// Coefficients as realised: numerator and denominator padded to order + 1 (a[0] == 1).
  const std::vector<double>& b() const { return b_; }
  const std::vector<double>& a() const { return a_; }

 private:
  // Coefficients are doubles (they come from a TransferFunction); each product promotes them
  // to Real, so for long double the arithmetic is the extended one at a fraction of the load
  // cost.
  std::vector<double> b_;    // numerator, padded to order + 1
  std::vector<double> a_;    // denominator, a_[0] == 1, padded to order + 1
  std::vector<Real> state_;  // order entries
  bool fir_;
};

extern template class BasicFilter<double>;
extern template class BasicFilter<long double>;

/// The closed loop's filter: double arithmetic.
using Filter = BasicFilter<double>;
/// The estimators' filter: long double (extended) arithmetic.
using ExtendedFilter = BasicFilter<long double>;

/// y = G x from rest, sample by sample with Filter::step (double).
std::vector<double> filter_signal(const TransferFunction& g, const std::vector<double>& x);
/// The same into a caller's buffer (resized to x.size()); out may not alias x.
void filter_signal_into(const TransferFunction& g, const std::vector<double>& x,
                        std::vector<double>& out);
/// y = G x from rest with ExtendedFilter::step's arithmetic (long double), bit for bit.
std::vector<double> filter_signal_extended(const TransferFunction& g, const std::vector<double>& x);
void filter_signal_extended_into(const TransferFunction& g, const std::vector<double>& x,
                                 std::vector<double>& out);

/// Largest order the delta-operator kernels take (higher orders run the extended shift form).
inline constexpr int kMaxDeltaKernelOrder = 12;

/// y = G x from rest in double, realised with the delta operator instead of the shift: G is
/// rewritten as a ratio of polynomials in delta = q - 1 (coefficients converted once in long
/// double) and run as direct form II transposed with every delay replaced by the accumulator
/// delta^-1 = q^-1 / (1 - q^-1). Poles clustered next to z = 1 (those of (Cfb + Cff)^-1) are
/// then well conditioned: about as accurate as filter_signal_extended, at double speed. Not
/// bit-identical to either. One signal, the scalar kernel (delta_filter); the fast path runs
/// many signals in SIMD lanes with the same bits (fastpath/, filter_lanes.hpp).
void filter_signal_delta_into(const TransferFunction& g, const std::vector<double>& x,
                              std::vector<double>& out);

/// The delta-operator realisation filter_signal_delta_into runs: b[j], a[j] are the
/// coefficients of delta^-j (order + 1 each, a[0] == 1). Returns the order.
int delta_coefficients(const TransferFunction& g, std::vector<double>& b, std::vector<double>& a);
/// kMaxDeltaKernelOrder.
int max_delta_kernel_order();
/// The scalar delta-operator kernel on one signal from rest: y[0..len) from x[0..len).
/// @throws ConfigError unless 1 <= order <= max_delta_kernel_order().
void delta_filter(int order, const double* b, const double* a, const double* x, double* y,
                  std::size_t len);
}  // namespace ffrig
