#include "extended_delta.hpp"

#include <algorithm>
#include <utility>

#include "ffrig/errors.hpp"

namespace ffrig::internal {
DeltaPolynomial lifted(DeltaPolynomial p, int k) {
  for (int i = 0; i < k; ++i) {
    p.c.push_back(0.0L);
    for (std::size_t j = p.c.size() - 1; j > 0; --j) p.c[j] += p.c[j - 1];
  }
  p.degree += k;
  return p;
}

DeltaPolynomial delta_polynomial(const Polynomial& p) {
  // c_j = sum_k p_k C(n - k, j), n = deg p.
  const int n = std::max(0, static_cast<int>(p.size()) - 1);
  DeltaPolynomial out{std::vector<long double>(static_cast<std::size_t>(n) + 1, 0.0L), n};
  for (int k = 0; k <= n && k < static_cast<int>(p.size()); ++k) {
    long double binom = 1;  // C(n - k, j)
    const int m = n - k;
    for (int j = 0; j <= m; ++j) {
      out.c[static_cast<std::size_t>(j)] +=
          static_cast<long double>(p[static_cast<std::size_t>(k)]) * binom;
      binom = binom * (m - j) / (j + 1);
    }
  }
  return out;
}

DeltaPolynomial scaled(DeltaPolynomial p, long double factor) {
  for (long double& v : p.c) v *= factor;
  return p;
}

DeltaPolynomial product(const DeltaPolynomial& a, const DeltaPolynomial& b) {
  DeltaPolynomial out{std::vector<long double>(a.c.size() + b.c.size() - 1, 0.0L),
                      a.degree + b.degree};
  for (std::size_t i = 0; i < a.c.size(); ++i)
    for (std::size_t j = 0; j < b.c.size(); ++j) out.c[i + j] += a.c[i] * b.c[j];
  return out;
}

DeltaPolynomial sum(const DeltaPolynomial& a, const DeltaPolynomial& b) {
  const int n = std::max(a.degree, b.degree);
  DeltaPolynomial out = lifted(a, n - a.degree);
  const DeltaPolynomial other = lifted(b, n - b.degree);
  out.c.resize(std::max(out.c.size(), other.c.size()), 0.0L);
  for (std::size_t j = 0; j < other.c.size(); ++j) out.c[j] += other.c[j];
  return out;
}

std::vector<DeltaPolynomial> delta_functions(const Basis& basis) {
  std::vector<DeltaPolynomial> out;
  for (std::size_t i = 0; i < basis.size(); ++i) out.push_back(delta_polynomial(basis[i].psi));
  return out;
}

DeltaFraction delta_fraction(const Basis& basis, const std::vector<DeltaPolynomial>& functions,
                             const Eigen::VectorXd& theta) {
  const std::size_t nb = basis.numerator_size();
  DeltaFraction out{{{0.0L}, 0}, delta_polynomial(Polynomial({1.0}))};
  for (std::size_t i = 0; i < functions.size(); ++i) {
    DeltaPolynomial& total = i < nb ? out.b : out.a;
    total = sum(total, scaled(functions[i], theta[static_cast<Eigen::Index>(i)]));
  }
  return out;
}

DeltaRecursion delta_recursion(const DeltaPolynomial& num, const DeltaPolynomial& den) {
  const int n = std::max(num.degree, den.degree);
  DeltaPolynomial b = lifted(num, n - num.degree), a = lifted(den, n - den.degree);
  b.c.resize(static_cast<std::size_t>(n) + 1, 0.0L);
  a.c.resize(static_cast<std::size_t>(n) + 1, 0.0L);
  // The coefficient of delta^n is p(q^-1)'s q^0 term.
  const long double lead = a.c[static_cast<std::size_t>(n)];
  if (lead == 0.0L)
    throw ConfigError("delta_recursion: the denominator must start with a non-zero term");
  // Coefficient of delta^-j is c_{n-j}, normalised by the leading one (delta_coefficients).
  std::vector<long double> bj(static_cast<std::size_t>(n) + 1), aj(bj.size());
  for (int j = 0; j <= n; ++j) {
    bj[static_cast<std::size_t>(j)] = b.c[static_cast<std::size_t>(n - j)] / lead;
    aj[static_cast<std::size_t>(j)] = a.c[static_cast<std::size_t>(n - j)] / lead;
  }
  return DeltaRecursion(std::move(bj), std::move(aj));
}

void delta_filter_extended(const DeltaPolynomial& num, const DeltaPolynomial& den,
                           const std::vector<double>& x, std::vector<long double>& out) {
  DeltaRecursion filter = delta_recursion(num, den);
  out.resize(x.size());
  for (std::size_t k = 0; k < x.size(); ++k) out[k] = filter.step(x[k]);
}

void delta_column_into(const std::vector<DeltaTerm>& terms, std::size_t n, double* out) {
  std::vector<long double> total, part;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    // The first term starts the sum (not 0 + it): a column of one term is that filter's bits.
    delta_filter_extended(terms[t].num, terms[t].den, *terms[t].x, t == 0 ? total : part);
    if (t > 0)
      for (std::size_t k = 0; k < n; ++k) total[k] += part[k];
  }
  for (std::size_t k = 0; k < n; ++k) out[k] = total.empty() ? 0.0 : static_cast<double>(total[k]);
}

}  // namespace ffrig::internal
