#include "mimo_rational_columns.hpp"

#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/instruments.hpp"
#include "mimo_exact_stage.hpp"

#include <optional>
#include <utility>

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
// with one rational entry (newton_moved).
std::vector<double> numerator_input(const CffStructure& cff, std::size_t i,
                                    const Eigen::VectorXd& theta_j, const Eigen::VectorXd& theta_b,
                                    const std::vector<double>& y) {
  const std::size_t scaled = scaled_row_entry(cff, cff.entries()[i].row);
  if (!cff.entries()[i].basis.rational() && scaled != static_cast<std::size_t>(-1))
    return a_ratio(cff, scaled, theta_b, theta_j, y);
  return over_a(cff, i, theta_j, y);
}

// The multi-axis loop at theta^j in delta and long double: every entry's B and A summed from the
// basis functions' delta coefficients (entry_fraction, as the one-axis regressor, the controllers
// and the exact stage sum them), Cfb's q^-1 coefficients converted as the one-axis regressor
// converts them, M = Cfb + Cff^j entry by entry and G = M^-1 = adj(Q) D / det(Q)
// (delta_inverse): each column is then one filter per measured signal, nothing rounded to double
// between its factors (extended_delta.hpp).
struct DeltaLoop {
  std::size_t n = 0;
  std::vector<DeltaFraction> f;                        // per entry, at theta^j (A = 1: polynomial)
  std::vector<std::optional<DeltaPolynomial>> mn, md;  // M_ab = mn / md (md absent: 1)
  std::vector<std::optional<DeltaEntry>> g;            // G_ab (absent: 0)
};

DeltaLoop delta_loop(const MimoLoopModel& m, const Eigen::VectorXd& theta_j) {
  DeltaLoop out;
  const std::size_t n = out.n = m.axes();
  out.mn.resize(n * n);
  out.md.resize(n * n);
  for (std::size_t i = 0; i < n * n; ++i)
    if (!is_zero(m.feedback[i])) {
      out.mn[i] = delta_polynomial(m.feedback[i].num());
      out.md[i] = delta_polynomial(m.feedback[i].den());
    }
  for (std::size_t e = 0; e < m.cff.entries().size(); ++e) {
    const CffEntry& entry = m.cff.entries()[e];
    out.f.push_back(entry_fraction(entry.basis, m.cff.entry_theta(theta_j, e)));
    const DeltaFraction& f = out.f.back();
    const std::size_t i = entry.row * n + entry.col;
    const bool rational = entry.basis.rational();
    if (out.mn[i]) {  // Cfb + B / A = (Nc A + Dc B) / (Dc A)
      out.mn[i] = sum(rational ? product(*out.mn[i], f.a) : *out.mn[i], product(*out.md[i], f.b));
      if (rational) out.md[i] = product(*out.md[i], f.a);
    } else {
      out.mn[i] = f.b;
      if (rational) out.md[i] = f.a;
    }
  }
  out.g = delta_inverse(out.mn, out.md, n,
                        "Cfb + Cff(theta) has a determinant with a zero leading coefficient: its "
                        "inverse, the loop's, is not causal");
  return out;
}

// The numerator and denominator of (F(theta_j + step) - F^j) of entry e, from the step itself
// (not a difference of rounded filters): Psi db for a polynomial entry, else
// (B_b A^j - B^j A_b) / (A_b A^j).
std::pair<DeltaPolynomial, std::optional<DeltaPolynomial>> entry_change(
    const MimoLoopModel& m, const DeltaLoop& loop, std::size_t e, const Eigen::VectorXd& theta_j,
    const Eigen::VectorXd& step) {
  const Basis& basis = m.cff.entries()[e].basis;
  if (!basis.rational()) return {entry_fraction(basis, m.cff.entry_theta(step, e)).b, {}};
  const DeltaFraction fb = entry_fraction(basis, m.cff.entry_theta(theta_j + step, e));
  const DeltaFraction& fj = loop.f[e];
  return {sum(product(fb.b, fj.a), scaled(product(fj.b, fb.a), -1.0L)), product(fb.a, fj.a)};
}

// p times an optional factor (absent: 1).
DeltaPolynomial times(const DeltaPolynomial& p, const std::optional<DeltaPolynomial>& f) {
  return f ? product(p, *f) : p;
}

// A(theta_j + step) - A^j of rational entry e, from the step: sum_k dtheta_a,k phi_k.
DeltaPolynomial denominator_change(const MimoLoopModel& m, std::size_t e,
                                   const Eigen::VectorXd& step) {
  const Basis& basis = m.cff.entries()[e].basis;
  const std::size_t nb = basis.numerator_size();
  const std::vector<DeltaPolynomial> functions = delta_functions(basis);
  const Eigen::VectorXd d = m.cff.entry_theta(step, e);
  DeltaPolynomial out{{0.0L}, 0};
  for (std::size_t k = nb; k < functions.size(); ++k)
    out = sum(out, scaled(functions[k], d[static_cast<Eigen::Index>(k)]));
  return out;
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

EntryInputs loop_dropped_inputs(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                                const Signals& r) {
  const std::size_t n = m.axes(), entries = m.cff.entries().size();
  const std::vector<TransferFunction> fj = m.cff.transfer_functions(theta_j);
  EntryInputs in{Signals(entries), Signals(entries)};
  for (std::size_t i = 0; i < entries; ++i) {
    const CffEntry& entry = m.cff.entries()[i];
    in.num[i] = over_a(m.cff, i, theta_j, r[entry.col]);
    if (!entry.basis.rational()) continue;
    in.den[i] = over_a(m.cff, i, theta_j, through(fj[entry.row * n + entry.col], r[entry.col]));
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

Eigen::MatrixXd rational_regressor_columns(const MimoLoopModel& m, const Eigen::VectorXd& theta_j,
                                           const Signals& y, const Signals& e,
                                           const Eigen::VectorXd& step) {
  const std::size_t n = m.axes(), N = y[0].size();
  const DeltaLoop loop = delta_loop(m, theta_j);
  const Eigen::VectorXd theta_b = theta_j + step;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n * N),
                                              static_cast<Eigen::Index>(m.cff.size()));
  std::vector<DeltaTerm> terms;
  for (std::size_t i = 0; i < m.cff.entries().size(); ++i) {
    const CffEntry& entry = m.cff.entries()[i];
    const std::size_t a = entry.row, nb = entry.basis.numerator_size();
    const std::vector<DeltaPolynomial> functions = delta_functions(entry.basis);
    const DeltaFraction& f = loop.f[i];
    // The numerator's input y_b / A^j, or (A_s,b / A^j_s) y_b in a row scaled by its rational s.
    const std::size_t s = scaled_row_entry(m.cff, a);
    const bool scaled_row = !entry.basis.rational() && s != static_cast<std::size_t>(-1);
    const DeltaPolynomial num_factor =
        scaled_row ? entry_fraction(m.cff.entries()[s].basis, m.cff.entry_theta(theta_b, s)).a
                   : DeltaPolynomial{{1.0L}, 0};
    const DeltaPolynomial& num_den = scaled_row ? loop.f[s].a : f.a;
    for (std::size_t c = 0; c < n; ++c) {
      const std::optional<DeltaEntry>& g = loop.g[c * n + a];
      if (!g) continue;  // G_ca = 0: the column is 0 in channel c
      for (std::size_t k = 0; k < functions.size(); ++k) {
        terms.clear();
        if (k < nb) {
          terms.push_back({product(product(functions[k], g->num), num_factor),
                           product(g->den, num_den), &y[entry.col]});
        } else {
          // -phi_k G_ca W_ab / A^j, W_ab = F^j_ab y_b + (M e)_a - sum_o (F_b,ao - F^j_ao) y_o.
          const DeltaPolynomial minus = product(scaled(functions[k], -1.0L), g->num);
          const DeltaPolynomial den = product(g->den, f.a);
          terms.push_back({product(minus, f.b), product(den, f.a), &y[entry.col]});
          for (std::size_t d = 0; d < n; ++d)
            if (loop.mn[a * n + d])
              terms.push_back(
                  {product(minus, *loop.mn[a * n + d]), times(den, loop.md[a * n + d]), &e[d]});
          for (std::size_t o = 0; o < m.cff.entries().size(); ++o) {
            const CffEntry& other = m.cff.entries()[o];
            if (other.row != a || other.col == entry.col) continue;
            const auto change = entry_change(m, loop, o, theta_j, step);
            terms.push_back({product(scaled(minus, -1.0L), change.first), times(den, change.second),
                             &y[other.col]});
          }
        }
        delta_column_into(terms, N,
                          out.col(static_cast<Eigen::Index>(m.cff.offset(i) + k)).data() + c * N);
      }
    }
  }
  return out;
}

Signals newton_moved(const MimoLoopModel& m, const Eigen::VectorXd& theta_j, const Signals& y,
                     const Eigen::VectorXd& step) {
  const std::size_t n = m.axes(), N = y[0].size();
  const DeltaLoop loop = delta_loop(m, theta_j);
  Signals out(n, std::vector<double>(N, 0.0));
  std::vector<DeltaTerm> terms;
  std::vector<double> channel(N);
  for (std::size_t c = 0; c < n; ++c) {
    terms.clear();
    for (std::size_t a = 0; a < n; ++a) {
      const std::size_t s = scaled_row_entry(m.cff, a);
      const std::optional<DeltaEntry>& g = loop.g[c * n + a];
      if (s == static_cast<std::size_t>(-1) || !g) continue;
      // G_ca (A_b - A^j) / A^j sum_o (F_b,ao - F^j_ao) y_o over the row's polynomial entries.
      const DeltaPolynomial num = product(g->num, denominator_change(m, s, step));
      const DeltaPolynomial den = product(g->den, loop.f[s].a);
      for (std::size_t o = 0; o < m.cff.entries().size(); ++o)
        if (m.cff.entries()[o].row == a && o != s)
          terms.push_back({product(num, entry_change(m, loop, o, theta_j, step).first), den,
                           &y[m.cff.entries()[o].col]});
    }
    if (!terms.empty()) delta_column_into(terms, N, out[c].data());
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
