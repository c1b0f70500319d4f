// Core-internal: polynomials in the delta operator (delta = q - 1) with long double
// coefficients, and the delta-operator filter (filter.hpp's filter_signal_delta_into) with
// coefficients, state and output in long double. The rational regressor (rational_estimator.cpp)
// forms each column as one such filter on the measured data, so that nothing is rounded to double
// between its factors. Products are taken in delta, not in q^-1: a factor (1 - q^-1)^n of a
// difference basis function is delta^n q^-n exactly, and its zeros at z = 1 stay exact through
// every product (in q^-1, one rounding of a product's coefficients turns them into a spurious
// gain at z = 1 that the filter integrates).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/delta_recursion.hpp"
#include "ffrig/polynomial.hpp"

namespace ffrig::internal {

/// q^degree p(q^-1) = sum_j c[j] delta^j.
struct DeltaPolynomial {
  std::vector<long double> c;
  int degree = 0;  ///< in q^-1
};

/// p(q^-1) of its own degree, converted in long double.
DeltaPolynomial delta_polynomial(const Polynomial& p);
DeltaPolynomial scaled(DeltaPolynomial p, long double factor);
DeltaPolynomial product(const DeltaPolynomial& a, const DeltaPolynomial& b);
DeltaPolynomial sum(const DeltaPolynomial& a, const DeltaPolynomial& b);
/// The same p(q^-1) written at degree p.degree + k (times q^k = (1 + delta)^k).
DeltaPolynomial lifted(DeltaPolynomial p, int k);

/// B(theta) = sum_i theta_b,i psi_i and A(theta) = 1 + sum_j theta_a,j phi_j of a rational basis,
/// each function converted to delta and the sums taken in long double (`functions`: the
/// delta_polynomial of every basis function, numerator first).
struct DeltaFraction {
  DeltaPolynomial b, a;
};
std::vector<DeltaPolynomial> delta_functions(const Basis& basis);
DeltaFraction delta_fraction(const Basis& basis, const std::vector<DeltaPolynomial>& functions,
                             const Eigen::VectorXd& theta);

/// num / den realised in delta (both lifted to the larger degree, normalised by den's q^0 term).
/// @throws ConfigError if den's leading coefficient (of q^0) is 0.
DeltaRecursion delta_recursion(const DeltaPolynomial& num, const DeltaPolynomial& den);

/// y = (num / den) x from rest, realised in the delta operator as filter_signal_delta_into does,
/// every operation in long double; out is resized to x.size().
/// @throws ConfigError if den's leading coefficient (of q^0) is 0.
void delta_filter_extended(const DeltaPolynomial& num, const DeltaPolynomial& den,
                           const std::vector<double>& x, std::vector<long double>& out);

/// One term of a regressor's column: (num / den) x, x a measured signal (not owned).
struct DeltaTerm {
  DeltaPolynomial num, den;
  const std::vector<double>* x = nullptr;
};

/// out[k] = sum_t (num_t / den_t) x_t, each term from rest (delta_filter_extended), summed in
/// long double in the terms' order and rounded to double once: the one-axis rational regressor's
/// columns and the multi-axis one's (mimo_rational_columns.hpp) are each formed so. A column
/// with no term is 0. `out` holds n samples; every x_t must have at least n.
void delta_column_into(const std::vector<DeltaTerm>& terms, std::size_t n, double* out);

}  // namespace ffrig::internal
