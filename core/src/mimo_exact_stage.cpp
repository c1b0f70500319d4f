// The exact stage of a multi-axis Cff with rational entries, P = Cff(theta0)^-1, in the delta
// operator and long double (mimo_stage.hpp): every product from the basis functions' delta
// coefficients on, as the one-axis exact plant (plant.hpp) and the rational regressor sum them,
// so that the stage lies in the model set to long double's rounding. The integrators (poles at
// z = 1) are exact zeros of the delta coefficients here, not coefficients cancelling to ~eps.
#include "mimo_exact_stage.hpp"

#include <string>
#include <utility>

#include "ffrig/errors.hpp"

namespace ffrig::internal {
namespace {

using Entry = std::optional<DeltaPolynomial>;  // empty: the zero polynomial

DeltaPolynomial one() { return DeltaPolynomial{{1.0L}, 0}; }

std::vector<std::size_t> all_but(std::size_t n, std::size_t skip) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < n; ++i)
    if (i != skip) v.push_back(i);
  return v;
}

// The minor of q on `rows` x `cols` by cofactor expansion along its first row.
Entry minor(const std::vector<Entry>& q, std::size_t n, const std::vector<std::size_t>& rows,
            const std::vector<std::size_t>& cols) {
  if (rows.size() == 1) return q[rows[0] * n + cols[0]];
  Entry out;
  const std::vector<std::size_t> sub_rows(rows.begin() + 1, rows.end());
  for (std::size_t j = 0; j < cols.size(); ++j) {
    const Entry& entry = q[rows[0] * n + cols[j]];
    if (!entry) continue;
    std::vector<std::size_t> sub_cols;
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (c != j) sub_cols.push_back(cols[c]);
    const Entry sub = minor(q, n, sub_rows, sub_cols);
    if (!sub) continue;
    const DeltaPolynomial term = scaled(product(*entry, *sub), j % 2 == 0 ? 1.0L : -1.0L);
    out = out ? sum(*out, term) : term;
  }
  return out;
}

bool all_zero(const DeltaPolynomial& p) {
  for (long double v : p.c)
    if (v != 0.0L) return false;
  return true;
}

// p / (1 - q^-1) = q^-1 p / delta: drops c_0 (exactly 0) and one degree.
void divide_by_difference(DeltaPolynomial& p) {
  p.c.erase(p.c.begin());
  --p.degree;
}

}  // namespace

std::vector<std::optional<DeltaEntry>> delta_inverse(const std::vector<Entry>& num,
                                                     const std::vector<Entry>& den, std::size_t n,
                                                     const std::string& non_causal) {
  std::vector<Entry> q(n * n);
  std::vector<DeltaPolynomial> d(n, one());
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < n; ++c)
      if (num[r * n + c] && den[r * n + c]) d[r] = product(d[r], *den[r * n + c]);
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < n; ++c) {
      if (!num[r * n + c]) continue;
      q[r * n + c] = num[r * n + c];
      for (std::size_t o = 0; o < n; ++o)
        if (o != c && num[r * n + o] && den[r * n + o])
          q[r * n + c] = product(*q[r * n + c], *den[r * n + o]);
    }
  const Entry det = minor(q, n, all_but(n, n), all_but(n, n));
  if (!det || det->c.size() <= static_cast<std::size_t>(det->degree) ||
      det->c[static_cast<std::size_t>(det->degree)] == 0.0L)
    throw ConfigError(non_causal);
  std::vector<std::optional<DeltaEntry>> p(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      Entry adj = n == 1 ? Entry(one()) : minor(q, n, all_but(n, j), all_but(n, i));
      if (!adj || all_zero(*adj)) continue;
      if ((i + j) % 2 == 1) adj = scaled(*adj, -1.0L);
      DeltaEntry x{product(*adj, d[j]), *det};
      // The integrators num and den share exactly (a rigid body's delta^2 per axis in det).
      while (x.num.c.size() > 1 && x.den.c.size() > 1 && x.num.c[0] == 0.0L && x.den.c[0] == 0.0L) {
        divide_by_difference(x.num);
        divide_by_difference(x.den);
      }
      p[i * n + j] = std::move(x);
    }
  return p;
}

std::vector<std::optional<DeltaEntry>> exact_stage_delta(const CffStructure& cff,
                                                         const Eigen::VectorXd& theta0) {
  const std::size_t n = cff.axes();
  std::vector<Entry> b(n * n), a(n * n);
  for (std::size_t e = 0; e < cff.entries().size(); ++e) {
    const CffEntry& entry = cff.entries()[e];
    const Eigen::VectorXd t = cff.entry_theta(theta0, e);
    const std::size_t i = entry.row * n + entry.col;
    const DeltaFraction f = entry_fraction(entry.basis, t);
    b[i] = f.b;
    if (entry.basis.rational()) a[i] = f.a;
  }
  return delta_inverse(b, a, n,
                       "Cff(theta0) has a determinant with a zero leading coefficient: its "
                       "inverse, the exact stage, is not causal");
}

DeltaFraction entry_fraction(const Basis& basis, const Eigen::VectorXd& theta) {
  const std::vector<DeltaPolynomial> functions = delta_functions(basis);
  if (basis.rational()) return delta_fraction(basis, functions, theta);
  DeltaPolynomial b{{0.0L}, 0};
  for (std::size_t k = 0; k < functions.size(); ++k)
    b = sum(b, scaled(functions[k], theta[static_cast<Eigen::Index>(k)]));
  return {std::move(b), one()};
}

std::vector<long double> q_coefficients(const DeltaPolynomial& p) {
  // (q - 1)^j q^-n = q^-(n-j) (1 - q^-1)^j: coefficient of q^-(n-j+m) is (-1)^m C(j, m).
  const auto n = static_cast<std::size_t>(p.degree);
  std::vector<long double> out(n + 1, 0.0L);
  for (std::size_t j = 0; j < p.c.size() && j <= n; ++j) {
    long double binom = 1.0L;  // C(j, m)
    for (std::size_t m = 0; m <= j; ++m) {
      out[n - j + m] += (m % 2 == 0 ? 1.0L : -1.0L) * binom * p.c[j];
      binom = binom * static_cast<long double>(j - m) / static_cast<long double>(m + 1);
    }
  }
  return out;
}

}  // namespace ffrig::internal

namespace ffrig {

ExtendedStage exact_stage_extended(const CffStructure& cff, const Eigen::VectorXd& theta0) {
  const std::size_t n = cff.axes();
  if (n == 1) return {exact_plant_extended(cff.entries()[0].basis, cff.entry_theta(theta0, 0))};
  const std::vector<std::optional<internal::DeltaEntry>> p =
      internal::exact_stage_delta(cff, theta0);
  ExtendedStage out(n * n);
  for (std::size_t i = 0; i < n * n; ++i)
    if (p[i]) out[i] = ExtendedPlant{internal::delta_recursion(p[i]->num, p[i]->den)};
  return out;
}

}  // namespace ffrig
