// Rational SISO discrete-time transfer functions in q^-1: G = B(q^-1) / A(q^-1), A[0] = 1.
#pragma once

#include <complex>
#include <string>
#include <vector>

#include "ffrig/polynomial.hpp"

namespace ffrig {

class TransferFunction {
 public:
  /// The identity (G = 1).
  TransferFunction();
  /// G = num / den; den[0] must be non-zero (causality). Both are divided by den[0].
  /// @throws ConfigError if den is empty or den[0] == 0.
  TransferFunction(Polynomial num, Polynomial den);
  /// A FIR filter, G = num.
  static TransferFunction fir(Polynomial num);

  const Polynomial& num() const { return num_; }
  const Polynomial& den() const { return den_; }
  /// max(deg num, deg den): the number of states of a direct-form realisation.
  int order() const;
  /// True if num[0] == 0, i.e. y(k) does not depend on x(k).
  bool strictly_proper() const { return num_[0] == 0.0; }

  /// this * other (series connection).
  TransferFunction series(const TransferFunction& other) const;
  /// this + other (parallel connection).
  TransferFunction parallel(const TransferFunction& other) const;
  /// this / (1 + this * loop): negative feedback with `loop` in the feedback path.
  TransferFunction feedback(const TransferFunction& loop) const;
  /// 1 / this. @throws ConfigError if num[0] == 0 (the inverse would not be causal).
  TransferFunction inverse() const;

  /// G(z = 1); +-inf for a pole at z = 1.
  double dc_gain() const;
  /// Frequency response at z (complex).
  std::complex<double> at(std::complex<double> z) const;
  std::vector<std::complex<double>> poles() const { return den_.roots_in_z(); }
  std::vector<std::complex<double>> zeros() const { return num_.roots_in_z(); }
  /// Largest |pole| (0 for FIR filters).
  double max_pole_magnitude() const;
  /// All poles strictly inside the unit circle.
  bool is_stable() const { return max_pole_magnitude() < 1.0; }

 private:
  Polynomial num_;
  Polynomial den_;
};

/// True iff every root (in z) of den(q^-1) lies strictly inside the unit circle, by the
/// Schur-Cohn (Jury) step-down recursion in long double: exact up to rounding and about 50
/// times cheaper than the eigenvalues of max_pole_magnitude(). False for den[0] == 0 or
/// non-finite coefficients.
bool schur_cohn_stable(const Polynomial& den);
/// The same on den[0..size) without allocating (up to degree 63), for the control loop's task
/// boundaries.
bool schur_cohn_stable(const double* den, std::size_t size);

/// Formats coefficients as "[c0, c1, ...]" for error messages and logs.
std::string describe(const Polynomial& p);

}  // namespace ffrig
