// The exact stage of a multi-axis Cff with rational entries, P = Cff(theta0)^-1, in long double
// (mimo_stage.hpp): every product from the basis functions on, so that the stage lies in the model
// set to long double's rounding, not double's.
#include <fmt/format.h>

#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_stage.hpp"

namespace ffrig {
namespace {

using Poly = std::vector<long double>;  // coefficients of q^-i; empty: the zero polynomial

Poly times(const Poly& a, const Poly& b) {
  if (a.empty() || b.empty()) return {};
  Poly out(a.size() + b.size() - 1, 0.0L);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

Poly plus(const Poly& a, const Poly& b, long double sign = 1.0L) {
  Poly out(std::max(a.size(), b.size()), 0.0L);
  for (std::size_t i = 0; i < a.size(); ++i) out[i] += a[i];
  for (std::size_t i = 0; i < b.size(); ++i) out[i] += sign * b[i];
  return out;
}

// sum_i theta_i psi_i over parameters [from, to) of `basis`, in long double.
Poly summed(const Basis& basis, const Eigen::VectorXd& theta, std::size_t from, std::size_t to) {
  Poly out;
  for (std::size_t i = from; i < to; ++i) {
    const std::vector<double>& psi = basis[i].psi.coefficients();
    if (out.size() < psi.size()) out.resize(psi.size(), 0.0L);
    const long double t = theta[static_cast<Eigen::Index>(i)];
    for (std::size_t k = 0; k < psi.size(); ++k) out[k] += static_cast<long double>(psi[k]) * t;
  }
  return out;
}

std::vector<std::size_t> all_but(std::size_t n, std::size_t skip) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < n; ++i)
    if (i != skip) v.push_back(i);
  return v;
}

Poly minor(const std::vector<Poly>& q, std::size_t n, const std::vector<std::size_t>& rows,
           const std::vector<std::size_t>& cols) {
  if (rows.size() == 1) return q[rows[0] * n + cols[0]];
  Poly out;
  const std::vector<std::size_t> sub_rows(rows.begin() + 1, rows.end());
  for (std::size_t j = 0; j < cols.size(); ++j) {
    const Poly& entry = q[rows[0] * n + cols[j]];
    if (entry.empty()) continue;
    std::vector<std::size_t> sub_cols;
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (c != j) sub_cols.push_back(cols[c]);
    out = plus(out, times(entry, minor(q, n, sub_rows, sub_cols)), j % 2 == 0 ? 1.0L : -1.0L);
  }
  return out;
}

// p / (1 - q^-1) by synthetic division if p's coefficients sum to 0 up to rounding.
bool divided_by_difference(Poly& p) {
  long double sum = 0.0L, scale = 0.0L;
  for (long double v : p) {
    sum += v;
    scale += std::fabs(v);
  }
  if (p.size() < 2 || std::fabs(sum) > 1e-12L * scale) return false;
  long double acc = 0.0L;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) p[i] = acc += p[i];
  p.pop_back();
  return true;
}

}  // namespace

std::vector<ExtendedPlant> exact_stage_extended(const CffStructure& cff,
                                                const Eigen::VectorXd& theta0) {
  const std::size_t n = cff.axes();
  if (n == 1) return {exact_plant_extended(cff.entries()[0].basis, cff.entry_theta(theta0, 0))};
  // F0_ab = B_ab / A_ab; D_a the product of row a's A, Q_ab = B_ab times the other A of row a.
  std::vector<Poly> b(n * n), a(n * n), q(n * n), d(n, Poly{1.0L});
  for (std::size_t e = 0; e < cff.entries().size(); ++e) {
    const CffEntry& entry = cff.entries()[e];
    const Eigen::VectorXd t = cff.entry_theta(theta0, e);
    const std::size_t nb = entry.basis.numerator_size();
    const std::size_t i = entry.row * n + entry.col;
    b[i] = summed(entry.basis, t, 0, nb);
    if (entry.basis.rational()) {
      a[i] = plus(Poly{1.0L}, summed(entry.basis, t, nb, entry.basis.size()));
      d[entry.row] = times(d[entry.row], a[i]);
    }
  }
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t c = 0; c < n; ++c) {
      if (b[r * n + c].empty()) continue;
      q[r * n + c] = b[r * n + c];
      for (std::size_t o = 0; o < n; ++o)
        if (o != c && !a[r * n + o].empty()) q[r * n + c] = times(q[r * n + c], a[r * n + o]);
    }
  const Poly det = minor(q, n, all_but(n, n), all_but(n, n));
  if (det.empty() || det[0] == 0.0L)
    throw ConfigError(
        "Cff(theta0) has a determinant with a zero leading coefficient: its inverse, the exact "
        "stage, is not causal");
  std::vector<ExtendedPlant> p(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      Poly adj = minor(q, n, all_but(n, j), all_but(n, i));
      bool zero = true;
      for (long double v : adj) zero = zero && v == 0.0L;
      if (zero) continue;
      if ((i + j) % 2 == 1)
        for (long double& v : adj) v = -v;
      Poly num = times(adj, d[j]), den = det;
      // The integrators num and den share (a rigid body's (1 - q^-1)^2 per axis in det).
      for (;;) {
        Poly n2 = num, d2 = den;
        if (!divided_by_difference(n2) || !divided_by_difference(d2)) break;
        num = std::move(n2);
        den = std::move(d2);
      }
      p[i * n + j] = {std::move(num), std::move(den)};
    }
  return p;
}

}  // namespace ffrig
