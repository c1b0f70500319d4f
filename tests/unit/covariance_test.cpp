// The covariance of an update for its coloured residual (estimator.hpp) and Table I at every
// update (theory.hpp; the stop rule's Wald test is in stop_rule_test.cpp): the filter algebra
// against dense hand-built matrices and an independent rational-filter route, the derivation of the
// residual against the loop's own noise response, and coverage / spread over realizations with
// tolerances from the sampling error.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/session.hpp"
#include "ffrig/stop_rule.hpp"
#include "ffrig/superposed_loop.hpp"
#include "ffrig/theory.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

// Lower-triangular Toeplitz matrix of h: (H x)(t) = sum_k h_k x(t - k), from rest.
Eigen::MatrixXd toeplitz(const std::vector<double>& h, Eigen::Index n) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index t = 0; t < n; ++t)
    for (Eigen::Index k = 0; k <= t && k < static_cast<Eigen::Index>(h.size()); ++k)
      m(t, t - k) = h[static_cast<std::size_t>(k)];
  return m;
}

TEST(Covariance, SandwichIsTheDenseCovarianceOfKZtHeps) {
  // delta = K Z^T H eps: cov = lambda^2 K Z^T H H^T Z K^T, and E sum rho^2 = lambda^2 tr(H H^T).
  const Eigen::Index n = 40;
  const std::vector<double> h = {1.0, -0.7, 0.2, 0.05};
  const auto a = test::noise(n, 11), b = test::noise(n, 12);
  Eigen::MatrixXd z(n, 2);
  for (Eigen::Index t = 0; t < n; ++t) z(t, 0) = a[t], z(t, 1) = 3.0 * b[t] + a[t];
  Eigen::MatrixXd K(2, 2);
  K << 0.3, -0.1, 0.2, 0.5;
  const Eigen::MatrixXd H = toeplitz(h, n);
  // h on each column reversed in time, by direct convolution.
  Eigen::MatrixXd rf(n, 2);
  for (Eigen::Index c = 0; c < 2; ++c) {
    std::vector<double> rev(static_cast<std::size_t>(n));
    for (Eigen::Index t = 0; t < n; ++t) rev[static_cast<std::size_t>(t)] = z(n - 1 - t, c);
    const auto f = test::convolve(h, rev, static_cast<std::size_t>(n));
    for (Eigen::Index t = 0; t < n; ++t) rf(t, c) = f[static_cast<std::size_t>(t)];
    // Reversed back, that is the adjoint: H^T z.
    const Eigen::VectorXd adj = H.transpose() * z.col(c);
    for (Eigen::Index t = 0; t < n; ++t) EXPECT_NEAR(rf(n - 1 - t, c), adj[t], 1e-12);
  }
  std::vector<double> impulse(static_cast<std::size_t>(n), 0.0);
  for (std::size_t k = 0; k < h.size(); ++k) impulse[k] = h[k];
  const double lambda2 = 2.5;
  const double squares = lambda2 * (H * H.transpose()).trace();  // its expectation
  double l2 = 0.0;
  const Eigen::MatrixXd cov = sandwich_covariance(K, rf, impulse, squares, &l2);
  EXPECT_NEAR(l2, lambda2, 1e-12 * lambda2);
  const Eigen::MatrixXd dense = lambda2 * K * z.transpose() * H * H.transpose() * z * K.transpose();
  EXPECT_LT((cov - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
}

TEST(Covariance, WhiteResidualGivesTheWhiteNoiseFormula) {
  // h = 1: the sandwich is lambda_hat^2 M J M^T / N of solve_iv, to rounding.
  const std::size_t n = 500;
  const auto x1 = test::noise(n, 1), x2 = test::noise(n, 2), w = test::noise(n, 3);
  Eigen::MatrixXd phi(n, 2), z(n, 2);
  Eigen::VectorXd e(n);
  for (std::size_t k = 0; k < n; ++k) {
    phi(k, 0) = 1e3 * x1[k];
    phi(k, 1) = 1e-4 * (x2[k] + 0.5 * x1[k]);
    z(k, 0) = x1[k] + 0.1 * w[k];
    z(k, 1) = x2[k];
    e(k) = 2e-3 * phi(k, 0) + 7e3 * phi(k, 1) + 0.01 * w[k];
  }
  const IvSolution s = solve_iv(z, phi, e, Eigen::MatrixXd(), 1e10, {"p", "q"});
  // delta = K sum z^T e, as the gain says.
  EXPECT_LT(test::max_relative_error(s.gain * (z.transpose() * e), s.delta), 1e-12);
  Eigen::MatrixXd rev = z.colwise().reverse();
  const double squares = s.residual_rms * s.residual_rms * static_cast<double>(n);
  const Eigen::MatrixXd cov = sandwich_covariance(s.gain, rev, test::impulse(n), squares);
  EXPECT_LT(((cov - s.covariance).cwiseAbs().cwiseQuotient(s.covariance.cwiseAbs())).maxCoeff(),
            1e-12);
}

TEST(Covariance, ResidualFilterIsTheRatioOfLoopPolynomials) {
  // L (1 + Psi delta (Cfb + Cff(theta))^-1) = L (Nc + Dc F(theta + delta)) / (Nc + Dc F(theta)),
  // built here as one rational filter from the polynomials and run in extended precision.
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  const Eigen::VectorXd theta = c.theta_init, delta = c.theta0 - c.theta_init;
  const TransferFunction l(Polynomial({0.4}), Polynomial({1.0, -0.6}));
  const Polynomial& nc = model.feedback.num();
  const Polynomial& dc = model.feedback.den();
  const TransferFunction ratio(l.num() * (nc + dc * model.basis.feedforward(theta + delta)),
                               l.den() * (nc + dc * model.basis.feedforward(theta)));
  const auto x = test::noise(3000, 5);
  std::vector<double> got;
  residual_filter_applied(model.basis, inverse_loop_filter(model, theta), l, delta, x, got);
  const std::vector<double> want = filter_signal_extended(ratio, x);
  double err = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    err = std::max(err, std::abs(got[k] - want[k]));
    scale = std::max(scale, std::abs(want[k]));
  }
  EXPECT_LT(err, 1e-7 * scale);
}

// Tasks of the paper's loop by superposition (S H = 1: e_v = -eps exactly).
struct Loop {
  explicit Loop(const RigConfig& c) : config(c), loop(c), model(loop_model(c)) {}
  TaskData task(const Eigen::VectorXd& theta, std::int64_t id, std::uint64_t realization) {
    std::vector<double> unforced;
    loop.unforced_error(realization, id, unforced);
    TaskData d;
    loop.fill_task(theta, id, unforced, d);
    d.theta = theta;
    return d;
  }
  RigConfig config;
  SuperposedLoop loop;
  LoopModel model;
};

// e - phi delta of a task, sample by sample.
std::vector<double> residual(const LoopModel& model, const TaskData& d,
                             const Eigen::VectorXd& delta) {
  const Eigen::MatrixXd phi = basis_filtered(model.basis, inverse_loop_filter(model, d.theta), d.y);
  std::vector<double> rho(d.e.size());
  for (std::size_t k = 0; k < rho.size(); ++k)
    rho[k] = d.e[k] - phi.row(static_cast<Eigen::Index>(k)).dot(delta);
  return rho;
}

TEST(Covariance, ResidualAtTheTrueUpdateIsTheLoopRatioOnTheNoise) {
  // The derivation behind the covariance: L e - L phi (theta0 - theta^j) = h0 e_v with
  // h0 = L (Cfb + Cff(theta0)) / (Cfb + Cff(theta^j)), e_v the loop's noise response. The
  // reference part cancels only up to the loop filter's numerical floor (~1e-9 of y, ~1e-10 m,
  // the size of the same residual without noise); a wrong noise filter would be off by the
  // size of the noise (~1e-8 m).
  RigConfig c = paper_setup();
  c.theta_init = Eigen::Vector2d(30.0, 9e-5);
  Loop lp(c);
  const TaskData d = lp.task(c.theta_init, 0, 3);
  RigConfig quiet = c;
  quiet.noise.model = NoiseModel::kNone;
  Loop lq(quiet);
  const std::vector<double> floor_rho =
      residual(lq.model, lq.task(c.theta_init, 0, 3), c.theta0 - c.theta_init);
  double floor = 0.0;
  for (double v : floor_rho) floor = std::max(floor, std::abs(v));
  std::vector<double> ev;
  lp.loop.noise_response(3, 0, ev);
  const TransferFunction g = inverse_loop_filter(lp.model, c.theta_init);
  const Eigen::VectorXd delta0 = c.theta0 - c.theta_init;
  const Eigen::MatrixXd phi = basis_filtered(lp.model.basis, g, d.y);
  std::vector<double> h_ev;
  residual_filter_applied(lp.model.basis, g, TransferFunction(), delta0, ev, h_ev);
  double err = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < d.e.size(); ++k) {
    const double rho = d.e[k] - phi.row(static_cast<Eigen::Index>(k)).dot(delta0);
    err = std::max(err, std::abs(rho - h_ev[k]));
    scale = std::max(scale, std::abs(h_ev[k]));
  }
  EXPECT_LT(floor, 0.01 * scale);
  EXPECT_LT(err, 2.0 * floor);
}

// m realizations of one update from theta: coverage of theta0 per parameter, the MC std and the
// mean data-based std.
struct Spread {
  Eigen::VectorXd coverage, mc_std, data_std, significant;
};
Spread spread(Loop& lp, Method method, const Eigen::VectorXd& theta, int m) {
  EstimatorConfig est = lp.config.estimator;
  est.method = method;
  const Eigen::Index n = theta.size();
  Eigen::MatrixXd th(m, n);
  Spread s{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n),
           Eigen::VectorXd::Zero(1)};
  EstimatorCache cache;
  for (int l = 0; l < m; ++l) {
    const auto r = static_cast<std::uint64_t>(l);
    const TaskData first = lp.task(theta, 0, r);
    TaskData second;
    if (method == Method::kMethod2) second = lp.task(theta, 1, r);
    const Update u = estimate_update_fast(lp.model, est, first,
                                          method == Method::kMethod2 ? &second : nullptr, cache);
    th.row(l) = u.theta_next.transpose();
    s.data_std += u.std / m;
    for (Eigen::Index i = 0; i < n; ++i)
      s.coverage[i] +=
          (u.ci95_low[i] <= lp.config.theta0[i] && lp.config.theta0[i] <= u.ci95_high[i]) /
          static_cast<double>(m);
    s.significant[0] +=
        wald_test(u.theta_next - lp.config.theta0, u.covariance, 0.05).significant ? 1.0 / m : 0.0;
  }
  const Eigen::RowVectorXd mean = th.colwise().mean();
  s.mc_std = ((th.rowwise() - mean).colwise().squaredNorm() / (m - 1)).cwiseSqrt().transpose();
  return s;
}

TEST(CovarianceMonteCarlo, FirstUpdateIntervalsCoverFromEitherSideForEveryInstrument) {
  // The first update from below (the paper's theta_init) and above theta0: the data-based
  // intervals cover theta0 at 0.95 +- z sqrt(0.95 0.05 / m), z Bonferroni-corrected over the
  // 4 methods x 2 sides x 2 parameters; the Wald test of theta_next - theta0 (the same
  // covariance, both parameters) rejects at 0.05 +- z sqrt(0.05 0.95 / m).
  const int m = 250;
  const Method methods[] = {Method::kMethod1, Method::kMethod2, Method::kProposed,
                            Method::kOptimal};
  const int cases = 4 * 2 * 3;
  const double z = test::bonferroni_z(cases);
  const double tol = z * std::sqrt(0.95 * 0.05 / m);
  RigConfig c = paper_setup();
  Loop lp(c);
  for (const Eigen::VectorXd& theta :
       {Eigen::VectorXd(c.theta_init), Eigen::VectorXd(Eigen::Vector2d(30.0, 9e-5))})
    for (Method method : methods) {
      const Spread s = spread(lp, method, theta, m);
      for (Eigen::Index i = 0; i < 2; ++i)
        EXPECT_NEAR(s.coverage[i], 0.95, tol)
            << method_name(method) << " theta_" << c.basis[static_cast<std::size_t>(i)].name
            << " from theta_" << c.basis[static_cast<std::size_t>(i)].name << " = " << theta[i];
      EXPECT_NEAR(s.significant[0], 0.05, tol) << method_name(method) << " Wald size";
    }
}

TEST(CovarianceMonteCarlo, PrefilteredUpdateStillCovers) {
  // L != 1 acts on phi and e only; the residual filter includes it.
  const int m = 250;
  const double z = test::bonferroni_z(2 * 2);
  const double tol = z * std::sqrt(0.95 * 0.05 / m);
  RigConfig c = paper_setup();
  c.estimator.prefilter = TransferFunction(Polynomial({0.3}), Polynomial({1.0, -0.7}));
  Loop lp(c);
  for (Method method : {Method::kMethod1, Method::kProposed}) {
    const Spread s = spread(lp, method, Eigen::Vector2d(30.0, 9e-5), m);
    for (Eigen::Index i = 0; i < 2; ++i)
      EXPECT_NEAR(s.coverage[i], 0.95, tol) << method_name(method) << " parameter " << i;
  }
}

TEST(CovarianceMonteCarlo, TableIAtTheFirstUpdateMatchesTheSpread) {
  // MC std of the first update from theta_init against the generalised Table I (the residual
  // filter at theta0), within z of the relative sampling error of a std, 1/sqrt(2 (m - 1)).
  const int m = 250;
  const double tol = test::bonferroni_z(2 * 2 * 3) / std::sqrt(2.0 * (m - 1));
  RigConfig c = paper_setup();
  Loop lp(c);
  const Eigen::VectorXd above = Eigen::Vector2d(30.0, 9e-5);
  for (const Eigen::VectorXd& theta : {Eigen::VectorXd(c.theta_init), above})
    for (Method method : {Method::kMethod1, Method::kProposed, Method::kOptimal}) {
      const Spread s = spread(lp, method, theta, m);
      TheoryPoint at{theta, c.theta0, c.theta0};
      const Eigen::MatrixXd p =
          *asymptotic_covariance(method, lp.model, lp.loop.reference(), c.noise.lambda, at);
      for (Eigen::Index i = 0; i < 2; ++i) {
        const double th = std::sqrt(p(i, i) / static_cast<double>(c.samples));
        EXPECT_NEAR(s.mc_std[i] / th, 1.0, tol) << method_name(method) << " parameter " << i;
      }
    }
}

TEST(Theory, GeneralisedTableIReducesToEquation6AtTheta0) {
  // theta_limit = theta_task: h = 1, the sandwich is lambda^2 R^-1 J R^-T (eq. 6), computed
  // here directly.
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  const std::vector<double> r = reference_signal(c);
  const Eigen::MatrixXd phi_r = basis_filtered(model.basis, process_sensitivity(model), r);
  const Eigen::MatrixXd z = basis_applied(model.basis, r);
  const double N = static_cast<double>(r.size());
  const Eigen::MatrixXd R = z.transpose() * phi_r / N, J = z.transpose() * z / N;
  const Eigen::MatrixXd eq6 =
      c.noise.lambda * c.noise.lambda * R.inverse() * J * R.inverse().transpose();
  const Eigen::MatrixXd p = *asymptotic_covariance(Method::kMethod1, model, r, c.noise.lambda,
                                                   TheoryPoint{c.theta0, c.theta0, c.theta0});
  EXPECT_LT(((p - eq6).cwiseAbs().cwiseQuotient(eq6.cwiseAbs())).maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace ffrig
