// The multi-axis stage's matrices: the structure of Cff, polynomial-matrix determinants and
// adjugates, the loop filter (Cfb + Cff)^-1 and the exact stage Cff(theta0)^-1.
#include "ffrig/mimo_stage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ffrig/errors.hpp"
#include "mimo_exact_stage.hpp"

namespace ffrig {
namespace {

bool empty_polynomial(const Polynomial& p) {
  return std::all_of(p.coefficients().begin(), p.coefficients().end(),
                     [](double c) { return c == 0.0; });
}

std::string axis_name(const std::vector<std::string>& names, std::size_t a) {
  return a < names.size() ? names[a] : std::to_string(a);
}

// det of the submatrix of q (n x n) on `rows` x `cols`, expanded along its first row.
Polynomial minor_determinant(const std::vector<Polynomial>& q, std::size_t n,
                             const std::vector<std::size_t>& rows,
                             const std::vector<std::size_t>& cols) {
  if (rows.size() == 1) return q[rows[0] * n + cols[0]];
  Polynomial out;
  const std::vector<std::size_t> sub_rows(rows.begin() + 1, rows.end());
  for (std::size_t j = 0; j < cols.size(); ++j) {
    const Polynomial& entry = q[rows[0] * n + cols[j]];
    if (empty_polynomial(entry)) continue;
    std::vector<std::size_t> sub_cols;
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (c != j) sub_cols.push_back(cols[c]);
    const Polynomial m = minor_determinant(q, n, sub_rows, sub_cols);
    if (m.empty()) continue;
    const Polynomial term = entry * m;
    out = out + (j % 2 == 0 ? term : term * -1.0);
  }
  return out;
}

std::vector<std::size_t> all_but(std::size_t n, std::size_t skip) {
  std::vector<std::size_t> v;
  for (std::size_t i = 0; i < n; ++i)
    if (i != skip) v.push_back(i);
  return v;
}

// The denominator D_a of Cfb's row a: the product of its distinct non-trivial denominators.
Polynomial row_denominator(const MimoLoopModel& m, std::size_t a) {
  const std::size_t n = m.axes();
  std::vector<const Polynomial*> distinct;
  for (std::size_t b = 0; b < n; ++b) {
    const TransferFunction& c = m.feedback[a * n + b];
    if (is_zero(c) || c.den().size() < 2) continue;
    if (std::none_of(distinct.begin(), distinct.end(),
                     [&](const Polynomial* d) { return *d == c.den(); }))
      distinct.push_back(&c.den());
  }
  if (distinct.empty()) return Polynomial({1.0});
  Polynomial d = *distinct[0];
  for (std::size_t i = 1; i < distinct.size(); ++i) d = d * *distinct[i];
  return d;
}

// Nc_ab (D_a / Dc_ab): Cfb_ab over the row's common denominator.
Polynomial feedback_over_row_denominator(const MimoLoopModel& m, std::size_t a, std::size_t b) {
  const std::size_t n = m.axes();
  const TransferFunction& c = m.feedback[a * n + b];
  if (is_zero(c)) return Polynomial();
  Polynomial num = c.num();
  std::vector<const Polynomial*> others;
  for (std::size_t j = 0; j < n; ++j) {
    const TransferFunction& o = m.feedback[a * n + j];
    if (is_zero(o) || o.den().size() < 2 || o.den() == c.den()) continue;
    if (std::none_of(others.begin(), others.end(),
                     [&](const Polynomial* d) { return *d == o.den(); }))
      others.push_back(&o.den());
  }
  for (const Polynomial* d : others) num = num * *d;
  return num;
}

void require_stable(const Polynomial& den, const Eigen::VectorXd& theta) {
  if (den.empty() || den[0] == 0.0)
    throw ConfigError("(Cfb + Cff(theta))^-1 of the multi-axis loop is not causal");
  if (schur_cohn_stable(den)) return;
  const double pole = TransferFunction(Polynomial({1.0}), den).max_pole_magnitude();
  if (!(pole < 1.0)) {
    std::string t;
    for (Eigen::Index i = 0; i < theta.size(); ++i)
      t += fmt::format("{}{:.9g}", i ? ", " : "", theta[i]);
    throw UnstableFilterError("(Cfb + Cff(theta))^-1 of the multi-axis loop at theta = [" + t + "]",
                              pole);
  }
}

// p / (1 - q^-1) by synthetic division, if p has a root at z = 1 (up to rounding).
bool divide_by_one_minus_q(Polynomial& p) {
  const std::vector<double> a = p.trimmed().coefficients();
  double sum = 0.0, scale = 0.0;
  for (double v : a) {
    sum += v;
    scale += std::abs(v);
  }
  if (a.size() < 2 || std::abs(sum) > 1e-12 * scale) return false;
  std::vector<double> q(a.size() - 1);
  double acc = 0.0;
  for (std::size_t i = 0; i + 1 < a.size(); ++i) q[i] = acc += a[i];
  p = Polynomial(std::move(q));
  return true;
}

// num / den without the factors (1 - q^-1) they share: a rigid-body stage's det(F0) holds
// (1 - q^-1)^(2n), of which adj(F0) holds all but two; left in, the plant's realisation would
// integrate the rounding of zeros that should cancel.
TransferFunction without_common_integrators(Polynomial num, Polynomial den) {
  for (;;) {
    Polynomial n2 = num, d2 = den;
    if (!divide_by_one_minus_q(n2) || !divide_by_one_minus_q(d2)) break;
    num = std::move(n2);
    den = std::move(d2);
  }
  return TransferFunction(num, den);
}

}  // namespace

CffStructure::CffStructure(std::size_t axes, std::vector<CffEntry> entries)
    : axes_(axes), entries_(std::move(entries)) {
  if (axes == 0 || axes > 8) throw ConfigError(fmt::format("a stage has 1..8 axes, not {}", axes));
  if (entries_.empty()) throw ConfigError("Cff has no entry");
  for (std::size_t e = 0; e < entries_.size(); ++e) {
    const CffEntry& c = entries_[e];
    if (c.row >= axes || c.col >= axes)
      throw ConfigError(fmt::format("Cff entry {} at ({}, {}) lies outside the {} x {} matrix", e,
                                    c.row, c.col, axes, axes));
    if (c.basis.size() == 0)
      throw ConfigError(fmt::format("Cff entry ({}, {}) has no basis", c.row, c.col));
    for (std::size_t f = 0; f < e; ++f)
      if (entries_[f].row == c.row && entries_[f].col == c.col)
        throw ConfigError(fmt::format("Cff entry ({}, {}) is named twice", c.row, c.col));
    offsets_.push_back(size_);
    size_ += c.basis.size();
  }
}

int CffStructure::find(std::size_t row, std::size_t col) const {
  for (std::size_t e = 0; e < entries_.size(); ++e)
    if (entries_[e].row == row && entries_[e].col == col) return static_cast<int>(e);
  return -1;
}

Eigen::VectorXd CffStructure::entry_theta(const Eigen::VectorXd& theta, std::size_t e) const {
  if (static_cast<std::size_t>(theta.size()) != size_)
    throw LengthMismatchError(
        fmt::format("theta has {} entries, the structure of Cff {}", theta.size(), size_));
  return theta.segment(static_cast<Eigen::Index>(offsets_[e]),
                       static_cast<Eigen::Index>(entries_[e].basis.size()));
}

std::vector<Polynomial> CffStructure::polynomials(const Eigen::VectorXd& theta) const {
  std::vector<Polynomial> f(axes_ * axes_);
  for (std::size_t e = 0; e < entries_.size(); ++e)
    f[entries_[e].row * axes_ + entries_[e].col] =
        entries_[e].basis.feedforward(entry_theta(theta, e));
  return f;
}

std::vector<std::string> CffStructure::names(const std::vector<std::string>& axis_names) const {
  std::vector<std::string> out;
  for (const CffEntry& c : entries_)
    for (const std::string& n : c.basis.names())
      out.push_back(
          fmt::format("{}[{},{}]", n, axis_name(axis_names, c.row), axis_name(axis_names, c.col)));
  return out;
}

bool CffStructure::rational() const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [](const CffEntry& c) { return c.basis.rational(); });
}

std::vector<TransferFunction> CffStructure::transfer_functions(const Eigen::VectorXd& theta) const {
  std::vector<TransferFunction> f(axes_ * axes_, zero_transfer_function());
  for (std::size_t e = 0; e < entries_.size(); ++e)
    f[entries_[e].row * axes_ + entries_[e].col] = entries_[e].basis.cff(entry_theta(theta, e));
  return f;
}

bool CffStructure::diagonal() const {
  return std::all_of(entries_.begin(), entries_.end(),
                     [](const CffEntry& c) { return c.row == c.col; });
}

TransferFunction zero_transfer_function() {
  return TransferFunction(Polynomial({0.0}), Polynomial({1.0}));
}

bool is_zero(const TransferFunction& g) { return empty_polynomial(g.num()); }

std::vector<TransferFunction> diagonal_matrix(const std::vector<TransferFunction>& diagonal) {
  const std::size_t n = diagonal.size();
  std::vector<TransferFunction> m(n * n, zero_transfer_function());
  for (std::size_t a = 0; a < n; ++a) m[a * n + a] = diagonal[a];
  return m;
}

Polynomial determinant(const std::vector<Polynomial>& q, std::size_t n) {
  if (n == 0 || q.size() != n * n || n > 8)
    throw ConfigError(fmt::format("determinant of a {}-entry matrix as {} x {}", q.size(), n, n));
  return minor_determinant(q, n, all_but(n, n), all_but(n, n));
}

std::vector<Polynomial> adjugate(const std::vector<Polynomial>& q, std::size_t n) {
  if (q.size() != n * n) throw ConfigError("adjugate: the matrix is not n x n");
  std::vector<Polynomial> adj(n * n);
  if (n == 1) {
    adj[0] = Polynomial({1.0});
    return adj;
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      const Polynomial m = minor_determinant(q, n, all_but(n, j), all_but(n, i));
      adj[i * n + j] = (i + j) % 2 == 0 ? m : m * -1.0;
    }
  return adj;
}

std::vector<TransferFunction> mimo_inverse_loop_filter(const MimoLoopModel& model,
                                                       const Eigen::VectorXd& theta) {
  const std::size_t n = model.axes();
  if (model.feedback.size() != n * n)
    throw ConfigError(fmt::format("Cfb has {} entries, a {}-axis stage needs {}",
                                  model.feedback.size(), n, n * n));
  const std::vector<Polynomial> f = model.cff.polynomials(theta);
  std::vector<Polynomial> d(n), q(n * n);
  for (std::size_t a = 0; a < n; ++a) d[a] = row_denominator(model, a);
  bool diagonal = true;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b) {
      Polynomial& e = q[a * n + b];
      e = feedback_over_row_denominator(model, a, b);
      if (!f[a * n + b].empty()) e = e + d[a] * f[a * n + b];
      if (a != b && !empty_polynomial(e)) diagonal = false;
    }
  std::vector<TransferFunction> g(n * n, zero_transfer_function());
  if (diagonal) {
    // The SISO form D_a / (N_a + D_a F_aa), one axis at a time.
    for (std::size_t a = 0; a < n; ++a) {
      require_stable(q[a * n + a], theta);
      g[a * n + a] = TransferFunction(d[a], q[a * n + a]);
    }
    return g;
  }
  const Polynomial det = determinant(q, n);
  require_stable(det, theta);
  const std::vector<Polynomial> adj = adjugate(q, n);
  for (std::size_t c = 0; c < n; ++c)
    for (std::size_t a = 0; a < n; ++a)
      if (!empty_polynomial(adj[c * n + a]))
        g[c * n + a] = TransferFunction(adj[c * n + a] * d[a], det);
  return g;
}

std::vector<TransferFunction> exact_stage(const CffStructure& cff, const Eigen::VectorXd& theta0) {
  const std::size_t n = cff.axes();
  if (cff.rational() && n == 1) return {exact_plant(cff.entries()[0].basis, theta0)};
  if (cff.rational()) {
    // F0 = D^-1 Q row by row (D_a the product of row a's denominators), so P = adj(Q) D / det(Q).
    std::vector<TransferFunction> p(n * n, zero_transfer_function());
    const std::vector<std::optional<internal::DeltaEntry>> x =
        internal::exact_stage_delta(cff, theta0);
    for (std::size_t i = 0; i < n * n; ++i) {
      if (!x[i]) continue;
      const std::vector<long double> num = internal::q_coefficients(x[i]->num),
                                     den = internal::q_coefficients(x[i]->den);
      p[i] = TransferFunction(Polynomial(std::vector<double>(num.begin(), num.end())),
                              Polynomial(std::vector<double>(den.begin(), den.end())));
    }
    return p;
  }
  const std::vector<Polynomial> f = cff.polynomials(theta0);
  const Polynomial det = determinant(f, n);
  if (det.empty() || det[0] == 0.0)
    throw ConfigError(
        "Cff(theta0) has a determinant with a zero leading coefficient: its "
        "inverse, the exact stage, is not causal");
  const std::vector<Polynomial> adj = adjugate(f, n);
  std::vector<TransferFunction> p(n * n, zero_transfer_function());
  for (std::size_t i = 0; i < n * n; ++i)
    if (!empty_polynomial(adj[i])) p[i] = without_common_integrators(adj[i], det);
  return p;
}

}  // namespace ffrig
