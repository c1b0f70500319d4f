#include "mimo_rational_columns.hpp"

#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/instruments.hpp"

namespace ffrig::internal {
namespace {

// g x from rest in long double (1 / A's roots are the anti-resonance's, next to z = 1).
std::vector<double> through(const TransferFunction& g, const std::vector<double>& x) {
  std::vector<double> out;
  filter_signal_extended_into(g, x, out);
  return out;
}

void add(std::vector<double>& to, const std::vector<double>& x, double sign = 1.0) {
  if (to.empty()) to.assign(x.size(), 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) to[k] += sign * x[k];
}

TransferFunction one_over_a(const CffEntry& entry, const Eigen::VectorXd& theta) {
  return TransferFunction(Polynomial({1.0}), entry.basis.denominator_polynomial(theta));
}

// x / A^j of entry e (x itself for a polynomial entry).
std::vector<double> over_a(const CffStructure& cff, std::size_t e, const Eigen::VectorXd& theta_j,
                           const std::vector<double>& x) {
  const CffEntry& entry = cff.entries()[e];
  if (!entry.basis.rational()) return x;
  return through(one_over_a(entry, cff.entry_theta(theta_j, e)), x);
}

// The one rational entry of row `row` if it shares the row only with polynomial entries (then
// the row's relation is multiplied by A0 / A^j of that entry: its W needs no estimate and the
// row's other entries' columns are (A0 / A^j) psi_o y_o, A0 at the estimate); else npos.
std::size_t scaled_row_entry(const CffStructure& cff, std::size_t row) {
  std::size_t found = static_cast<std::size_t>(-1);
  int rational = 0, in_row = 0;
  for (std::size_t e = 0; e < cff.entries().size(); ++e) {
    if (cff.entries()[e].row != row) continue;
    ++in_row;
    if (cff.entries()[e].basis.rational()) {
      ++rational;
      found = e;
    }
  }
  return rational == 1 && in_row > 1 ? found : static_cast<std::size_t>(-1);
}

// (A(theta) / A(theta_j)) x of rational entry e.
std::vector<double> a_ratio(const CffStructure& cff, std::size_t e, const Eigen::VectorXd& theta,
                            const Eigen::VectorXd& theta_j, const std::vector<double>& x) {
  const Basis& basis = cff.entries()[e].basis;
  return through(TransferFunction(basis.denominator_polynomial(cff.entry_theta(theta, e)),
                                  basis.denominator_polynomial(cff.entry_theta(theta_j, e))),
                 x);
}

// Entry i's numerator input: y_b / A^j, or (A_b / A^j) y_b for a polynomial entry in a row
// with one rational entry (newton_offset).
std::vector<double> numerator_input(const CffStructure& cff, std::size_t i,
                                    const Eigen::VectorXd& theta_j, const Eigen::VectorXd& theta_b,
                                    const std::vector<double>& y) {
  const std::size_t scaled = scaled_row_entry(cff, cff.entries()[i].row);
  if (!cff.entries()[i].basis.rational() && scaled != static_cast<std::size_t>(-1))
    return a_ratio(cff, scaled, theta_b, theta_j, y);
  return over_a(cff, i, theta_j, y);
}

}  // namespace

bool rational_shares_row(const CffStructure& cff) {
  for (const CffEntry& e : cff.entries()) {
    if (!e.basis.rational()) continue;
    int in_row = 0;
    for (const CffEntry& o : cff.entries()) in_row += o.row == e.row ? 1 : 0;
    if (in_row > 1) return true;
  }
  return false;
}

Eigen::MatrixXd rational_stacked_columns(const MimoLoopModel& m, const LoopInverse* g,
                                         const EntryInputs& in, std::size_t N) {
  const std::size_t n = m.axes();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n * N),
                                              static_cast<Eigen::Index>(m.cff.size()));
  Eigen::MatrixXd psi;
  Signals slot(n), filtered;
  for (std::size_t e = 0; e < m.cff.entries().size(); ++e) {
    const CffEntry& entry = m.cff.entries()[e];
    const std::size_t nb = entry.basis.numerator_size();
    for (int part = 0; part < (entry.basis.rational() ? 2 : 1); ++part) {
      const std::vector<double>& x = part == 0 ? in.num[e] : in.den[e];
      const Basis functions =
          part == 0 ? entry.basis.numerator_basis() : Basis(entry.basis.denominator());
      const auto at = static_cast<Eigen::Index>(m.cff.offset(e) + (part == 0 ? 0 : nb));
      if (g) {
        for (auto& v : slot) v.clear();
        slot[entry.row] = x;
        g->apply(slot, filtered);
      }
      for (std::size_t c = 0; c < n; ++c) {
        if ((!g || g->diagonal()) && c != entry.row) continue;
        basis_applied_into(functions, g ? filtered[c].data() : x.data(), N, psi);
        out.block(static_cast<Eigen::Index>(c * N), at, static_cast<Eigen::Index>(N), psi.cols()) =
            part == 0 ? psi : Eigen::MatrixXd(-psi);
      }
    }
  }
  return out;
}

EntryInputs measured_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                            const Signals& y, const Signals& e, const Eigen::VectorXd& step) {
  const std::size_t n = m.axes(), entries = m.cff.entries().size();
  const std::vector<TransferFunction> fj = m.cff.transfer_functions(theta_j);
  const std::vector<TransferFunction> fb = m.cff.transfer_functions(theta_j + step);
  // (M e)_a = sum_b Cfb_ab e_b + sum over row a's entries of F^j e.
  Signals me(n);
  for (std::size_t a = 0; a < n; ++a) {
    me[a].assign(y[a].size(), 0.0);
    for (std::size_t b = 0; b < n; ++b)
      if (!is_zero(m.feedback[a * n + b])) add(me[a], through(m.feedback[a * n + b], e[b]));
  }
  for (const CffEntry& entry : m.cff.entries())
    add(me[entry.row], through(fj[entry.row * n + entry.col], e[entry.col]));
  EntryInputs in{Signals(entries), Signals(entries)};
  const Eigen::VectorXd theta_b = theta_j + step;
  for (std::size_t i = 0; i < entries; ++i) {
    const CffEntry& entry = m.cff.entries()[i];
    in.num[i] = numerator_input(m.cff, i, theta_j, theta_b, y[entry.col]);
    if (!entry.basis.rational()) continue;
    std::vector<double> w = through(fj[entry.row * n + entry.col], y[entry.col]);
    add(w, me[entry.row]);
    // W_ab = F0_ab y_b with the row's other entries at the estimate.
    for (const CffEntry& other : m.cff.entries()) {
      if (other.row != entry.row || other.col == entry.col) continue;
      const std::size_t at = other.row * n + other.col;
      add(w, through(fb[at], y[other.col]), -1.0);
      add(w, through(fj[at], y[other.col]));
    }
    in.den[i] = over_a(m.cff, i, theta_j, w);
  }
  return in;
}

EntryInputs reference_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                             const Signals& r) {
  const std::size_t entries = m.cff.entries().size();
  EntryInputs in{Signals(entries), Signals(entries)};
  for (std::size_t i = 0; i < entries; ++i) {
    in.num[i] = over_a(m.cff, i, theta_j, r[m.cff.entries()[i].col]);
    if (m.cff.entries()[i].basis.rational()) in.den[i] = in.num[i];
  }
  return in;
}

EntryInputs predicted_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                             const Eigen::VectorXd& theta_b, const LoopInverse& g_b,
                             const Signals& r) {
  const std::size_t n = m.axes(), N = r[0].size(), entries = m.cff.entries().size();
  const std::vector<TransferFunction> fj = m.cff.transfer_functions(theta_j);
  const std::vector<TransferFunction> fb = m.cff.transfer_functions(theta_b);
  Signals df(n, std::vector<double>(N, 0.0)), moved;
  for (const CffEntry& entry : m.cff.entries()) {
    const std::size_t at = entry.row * n + entry.col;
    add(df[entry.row], through(fb[at], r[entry.col]));
    add(df[entry.row], through(fj[at], r[entry.col]), -1.0);
  }
  g_b.apply(df, moved);
  Signals y = r;
  for (std::size_t c = 0; c < n; ++c) add(y[c], moved[c], -1.0);
  EntryInputs in{Signals(entries), Signals(entries)};
  for (std::size_t i = 0; i < entries; ++i) {
    const CffEntry& entry = m.cff.entries()[i];
    in.num[i] = numerator_input(m.cff, i, theta_j, theta_b, y[entry.col]);
    if (!entry.basis.rational()) continue;
    in.den[i] = over_a(m.cff, i, theta_j, through(fb[entry.row * n + entry.col], y[entry.col]));
  }
  return in;
}

Signals newton_offset(const MimoLoopModel& m, const Eigen::VectorXd& theta_j, const Signals& y,
                      const Eigen::VectorXd& step) {
  const std::size_t n = m.axes();
  const Eigen::VectorXd theta_b = theta_j + step;
  Signals out(n);
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t scaled = scaled_row_entry(m.cff, a);
    if (scaled == static_cast<std::size_t>(-1)) continue;
    // sum_o (F_b,ao - F^j_ao) y_o over the row's polynomial entries, times (A_b - A^j) / A^j.
    std::vector<double> moved(y[a].size(), 0.0);
    for (std::size_t e = 0; e < m.cff.entries().size(); ++e) {
      const CffEntry& other = m.cff.entries()[e];
      if (other.row != a || e == scaled) continue;
      const Eigen::VectorXd d = m.cff.entry_theta(step, e);
      add(moved,
          through(TransferFunction(other.basis.feedforward(d), Polynomial({1.0})), y[other.col]));
    }
    const Basis& basis = m.cff.entries()[scaled].basis;
    const Polynomial aj = basis.denominator_polynomial(m.cff.entry_theta(theta_j, scaled));
    const Polynomial ab = basis.denominator_polynomial(m.cff.entry_theta(theta_b, scaled));
    out[a] = through(TransferFunction(ab - aj, aj), moved);
  }
  return out;
}

void rational_residual_adjoint(const MimoLoopModel& m, const LoopInverse& gt,
                               const TransferFunction& prefilter,
                               const TransferFunction& noise_filter, bool coloured,
                               const Eigen::VectorXd& theta_j, const Eigen::VectorXd& theta_next,
                               const Signals& x, Signals& out) {
  const std::size_t n = m.axes(), N = x[0].size();
  Signals a = x, v;
  for (auto& s : a) {
    if (!ffrig::is_identity(prefilter)) s = through(prefilter, s);
    if (coloured && !ffrig::is_identity(noise_filter)) s = through(noise_filter, s);
  }
  gt.apply(a, v);
  // D_a = 1 + sum (A' - A^j) / A^j over row a's rational entries.
  Signals dv = v;
  for (std::size_t e = 0; e < m.cff.entries().size(); ++e) {
    const CffEntry& entry = m.cff.entries()[e];
    if (!entry.basis.rational()) continue;
    const Polynomial aj = entry.basis.denominator_polynomial(m.cff.entry_theta(theta_j, e));
    const Polynomial an = entry.basis.denominator_polynomial(m.cff.entry_theta(theta_next, e));
    add(dv[entry.row], through(TransferFunction(an - aj, aj), v[entry.row]));
  }
  const std::vector<TransferFunction> fn = m.cff.transfer_functions(theta_next);
  out.assign(n, std::vector<double>(N, 0.0));
  for (std::size_t r = 0; r < n; ++r)
    for (std::size_t d = 0; d < n; ++d) {
      if (!is_zero(fn[r * n + d])) add(out[d], through(fn[r * n + d], dv[r]));
      if (!coloured && !is_zero(m.feedback[r * n + d]))
        add(out[d], through(m.feedback[r * n + d], dv[r]));
    }
}

}  // namespace ffrig::internal
