#include "mimo_loop_inverse.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <cmath>
#include <complex>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"

namespace ffrig::internal {

LoopInverse::LoopInverse(const MimoLoopModel& model, const Eigen::VectorXd& theta, bool transposed)
    : n_(model.axes()) {
  const std::size_t n = n_;
  off_.assign(n * n, zero_transfer_function());
  if (model.cff.rational()) {
    build_rational(model, theta, transposed);
  } else {
    build_polynomial(model, theta, transposed);
  }
  Eigen::MatrixXd a0 =
      Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      if (a != b)
        a0(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
            g_[a].num()[0] * off_[a * n + b].num()[0];
  instantaneous_.compute(a0);
  require_stable(model, theta);
}

void LoopInverse::build_polynomial(const MimoLoopModel& model, const Eigen::VectorXd& theta,
                                   bool transposed) {
  const std::size_t n = n_;
  const std::vector<Polynomial> f = model.cff.polynomials(theta);
  for (std::size_t a = 0; a < n; ++a) {
    const TransferFunction& c = model.feedback[a * n + a];
    const Polynomial& fa = f[a * n + a];
    // Dc / (Nc + Dc F), as inverse_loop_filter forms it.
    g_.emplace_back(c.den(), fa.empty() ? c.num() : c.num() + c.den() * fa);
    for (std::size_t b = 0; b < n; ++b) {
      if (a == b) continue;
      const TransferFunction& cab = model.feedback[a * n + b];
      const Polynomial& fab = f[a * n + b];
      TransferFunction m = is_zero(cab) ? zero_transfer_function() : cab;
      if (!fab.empty())
        m = is_zero(cab) ? TransferFunction::fir(fab)
                         : TransferFunction(cab.num() + cab.den() * fab, cab.den());
      if (is_zero(m)) continue;
      off_[transposed ? b * n + a : a * n + b] = m;
      diagonal_ = false;
    }
  }
}

void LoopInverse::build_rational(const MimoLoopModel& model, const Eigen::VectorXd& theta,
                                 bool transposed) {
  // The same split with Cff_ab = B_ab / A_ab: 1 / M_aa = Dc A / (Nc A + Dc B), and
  // M_ab = Cfb_ab + B / A = (Nc A + Dc B) / (Dc A) off the diagonal.
  const std::size_t n = n_;
  const std::vector<TransferFunction> f = model.cff.transfer_functions(theta);
  for (std::size_t a = 0; a < n; ++a) {
    const TransferFunction& c = model.feedback[a * n + a];
    const TransferFunction& fa = f[a * n + a];
    if (is_zero(fa))
      g_.emplace_back(c.den(), c.num());
    else
      g_.emplace_back(c.den() * fa.den(), c.num() * fa.den() + c.den() * fa.num());
    for (std::size_t b = 0; b < n; ++b) {
      if (a == b) continue;
      const TransferFunction& cab = model.feedback[a * n + b];
      const TransferFunction& fab = f[a * n + b];
      TransferFunction m = is_zero(cab) ? zero_transfer_function() : cab;
      if (!is_zero(fab))
        m = is_zero(cab) ? fab
                         : TransferFunction(cab.num() * fab.den() + cab.den() * fab.num(),
                                            cab.den() * fab.den());
      if (is_zero(m)) continue;
      off_[transposed ? b * n + a : a * n + b] = m;
      diagonal_ = false;
    }
  }
}

void LoopInverse::require_stable(const MimoLoopModel& model, const Eigen::VectorXd& theta) const {
  // The diagonal loops: the SISO test of each 1 / M_aa.
  for (const TransferFunction& g : g_)
    if (!schur_cohn_stable(g.den()))
      throw UnstableFilterError("(Cfb + Cff(theta))^-1 of the multi-axis loop: a diagonal loop",
                                g.max_pole_magnitude());
  if (diagonal_) return;
  // The coupling: M = Dg (I + K), K = Dg^-1 Off stable, so M^-1 is stable iff det(I + K(z))
  // does not wind around 0 on the unit circle (the generalised Nyquist criterion). det(Q)'s
  // roots would say the same, but its coefficients misplace roots clustered next to z = 1.
  const auto n = static_cast<Eigen::Index>(n_);
  constexpr int kPoints = 8192;
  double phase = 0.0;
  std::complex<double> previous;
  double smallest = INFINITY;
  for (int m = 0; m <= kPoints; ++m) {
    const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * m / kPoints);
    Eigen::MatrixXcd k = Eigen::MatrixXcd::Identity(n, n);
    for (Eigen::Index a = 0; a < n; ++a)
      for (Eigen::Index b = 0; b < n; ++b)
        if (a != b && !is_zero(off_[static_cast<std::size_t>(a * n + b)]))
          k(a, b) = g_[static_cast<std::size_t>(a)].at(z) *
                    off_[static_cast<std::size_t>(a * n + b)].at(z);
    const std::complex<double> d = k.determinant();
    smallest = std::min(smallest, std::abs(d));
    if (m > 0) phase += std::arg(d / previous);
    previous = d;
  }
  const long winding = std::lround(phase / (2.0 * M_PI));
  if (winding == 0 && smallest > 0.0) return;
  double pole = 1.0;  // for the message: det(Q)'s largest root, as far as its coefficients say
  try {
    mimo_inverse_loop_filter(model, theta);
  } catch (const UnstableFilterError& e) {
    pole = e.max_pole_magnitude();
  } catch (const ConfigError&) {
    // A rational Cff has no polynomial det(Q) here: the message goes without its root.
  }
  throw UnstableFilterError(
      fmt::format("(Cfb + Cff(theta))^-1 of the multi-axis loop: det(I + K) winds {} times "
                  "around 0 (the coupling entries destabilise it)",
                  winding),
      pole);
}

void LoopInverse::apply(const std::vector<std::vector<double>>& x,
                        std::vector<std::vector<double>>& out) const {
  const std::size_t n = n_;
  std::size_t N = 0;
  for (const auto& s : x) N = std::max(N, s.size());
  out.resize(n);
  if (diagonal_) {
    for (std::size_t a = 0; a < n; ++a) {
      if (x[a].empty()) {
        out[a].assign(N, 0.0);
        continue;
      }
      filter_signal_delta_into(g_[a], x[a], out[a]);
    }
    return;
  }
  std::vector<ExtendedFilter> g;
  for (const TransferFunction& t : g_) g.emplace_back(t);
  struct Off {
    std::size_t a, b;
    ExtendedFilter f;
  };
  std::vector<Off> off;
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      if (!is_zero(off_[a * n + b])) off.push_back({a, b, ExtendedFilter(off_[a * n + b])});
  for (auto& s : out) s.assign(N, 0.0);
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(n)), w(static_cast<Eigen::Index>(n));
  std::vector<double> s(n);
  for (std::size_t k = 0; k < N; ++k) {
    // w_a(k) = g0_a (x_a(k) - sum_b (m0_ab w_b(k) + peek M_ab)) + peek g_a, solved for w(k).
    for (std::size_t a = 0; a < n; ++a) s[a] = x[a].empty() ? 0.0 : x[a][k];
    for (const Off& o : off) s[o.a] -= o.f.peek();
    for (std::size_t a = 0; a < n; ++a)
      rhs[static_cast<Eigen::Index>(a)] = g_[a].num()[0] * s[a] + g[a].peek();
    w = instantaneous_.solve(rhs);
    for (std::size_t a = 0; a < n; ++a) s[a] = x[a].empty() ? 0.0 : x[a][k];
    for (Off& o : off) s[o.a] -= o.f.step(w[static_cast<Eigen::Index>(o.b)]);
    for (std::size_t a = 0; a < n; ++a) {
      g[a].step(s[a]);
      out[a][k] = w[static_cast<Eigen::Index>(a)];
    }
  }
}

}  // namespace ffrig::internal
