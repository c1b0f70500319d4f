// Core-internal: the exact stage of a multi-axis Cff with rational entries, P = Cff(theta0)^-1,
// as delta-operator polynomials in long double (mimo_stage.hpp's exact_stage_extended realises
// them, exact_stage rounds them to q^-1 coefficients in double).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "extended_delta.hpp"
#include "ffrig/mimo_stage.hpp"

namespace ffrig::internal {

struct DeltaEntry {
  DeltaPolynomial num, den;
};

/// M^-1 of an n x n matrix M_ab = num_ab / den_ab (row-major; an absent num is 0, an absent den
/// 1): D_a the product of row a's den, Q_ab = num_ab times the other den of row a, M^-1 =
/// adj(Q) D / det(Q), the factors delta that an entry's num and den share exactly divided out
/// (absent where adj(Q) is 0). @throws ConfigError(non_causal) if det(Q)'s q^0 coefficient is 0.
std::vector<std::optional<DeltaEntry>> delta_inverse(
    const std::vector<std::optional<DeltaPolynomial>>& num,
    const std::vector<std::optional<DeltaPolynomial>>& den, std::size_t n,
    const std::string& non_causal);

/// An entry's B and A at its theta, summed from the basis functions' delta coefficients
/// (delta_fraction; A = 1 for a polynomial entry).
DeltaFraction entry_fraction(const Basis& basis, const Eigen::VectorXd& theta);

/// n x n row-major, an absent entry empty: F0_ab = B_ab / A_ab summed as the one-axis basis sums
/// them (delta_fraction), D_a the product of row a's A, Q_ab = B_ab times the other A of row a,
/// P = adj(Q) D / det(Q), the factors delta that num and den share exactly divided out.
/// @throws ConfigError if det(Q) has a zero q^0 coefficient (the stage is not causal).
std::vector<std::optional<DeltaEntry>> exact_stage_delta(const CffStructure& cff,
                                                         const Eigen::VectorXd& theta0);

/// p(q^-1)'s coefficients from its delta form: q^n p = sum_j c_j (q - 1)^j.
std::vector<long double> q_coefficients(const DeltaPolynomial& p);

}  // namespace ffrig::internal
