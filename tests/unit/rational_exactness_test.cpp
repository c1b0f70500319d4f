// Noise-free exactness of the rational estimator, against a reference loop in quadruple
// precision: which part of an update's error is the data's (the rig's loop) and which the
// estimator's (the regressor's filters and the solve). docs/rational.md, "How exact".
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ffrig/closed_loop.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/rational_estimator.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

// GCC's binary128 (113-bit mantissa): the reference loop's rounding is ~1e-30 of its signals.
__extension__ typedef __float128 Quad;

const std::vector<Method>& kPaperMethods = test::paper_methods();

RigConfig noise_free() { return test::two_mass_noise_free(); }

using QuadPolynomial = std::vector<Quad>;

QuadPolynomial promoted(const Polynomial& p) {
  QuadPolynomial out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out[i] = p[i];
  return out;
}

// B (first) or A (theta's tail, constant term 1) of theta, summed from the double psi_i in quad
// (each product exact): the stage and Cff exactly as the basis defines them.
QuadPolynomial combined(const std::vector<BasisFunction>& fns, const Eigen::VectorXd& theta,
                        Eigen::Index offset, Quad constant) {
  std::size_t length = 1;
  for (const auto& f : fns) length = std::max(length, f.psi.size());
  QuadPolynomial out(length, 0);
  out[0] = constant;
  for (std::size_t i = 0; i < fns.size(); ++i)
    for (std::size_t k = 0; k < fns[i].psi.size(); ++k)
      out[k] += Quad(fns[i].psi[k]) * Quad(theta[offset + static_cast<Eigen::Index>(i)]);
  return out;
}

QuadPolynomial times(const QuadPolynomial& a, const QuadPolynomial& b) {
  QuadPolynomial out(a.size() + b.size() - 1, 0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) out[i + j] += a[i] * b[j];
  return out;
}

QuadPolynomial plus(QuadPolynomial a, const QuadPolynomial& b) {
  if (b.size() > a.size()) a.resize(b.size(), 0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}

// sum_{i >= from} c_i x(k - i)
Quad history(const QuadPolynomial& c, const std::vector<Quad>& x, std::size_t k, std::size_t from) {
  Quad s = 0;
  for (std::size_t i = from; i < c.size() && i <= k; ++i) s += c[i] * x[k - i];
  return s;
}

// (num / den) x from rest, direct form.
std::vector<Quad> filtered(const QuadPolynomial& num, const QuadPolynomial& den,
                           const std::vector<Quad>& x) {
  std::vector<Quad> y(x.size());
  for (std::size_t k = 0; k < x.size(); ++k)
    y[k] = (history(num, x, k, 0) - history(den, y, k, 1)) / den[0];
  return y;
}

// The noise-free task of the exact two-mass stage run at theta, every signal in quad and rounded
// to double once (as a perfect rig would measure it).
TaskData quad_task(const RigConfig& c, const Eigen::VectorXd& theta, std::int64_t task) {
  const auto& num = c.basis.functions();
  const auto& den = c.basis.denominator();
  const auto nb = static_cast<Eigen::Index>(num.size());
  const QuadPolynomial b = combined(num, theta, 0, 0), a = combined(den, theta, nb, 1);
  const QuadPolynomial b0 = combined(num, c.theta0, 0, 0), a0 = combined(den, c.theta0, nb, 1);
  const QuadPolynomial nc = promoted(c.feedback.num()), dc = promoted(c.feedback.den());
  TaskData d;
  d.task = task;
  d.theta = theta;
  d.r = reference_signal(c);
  const std::size_t n = d.r.size();
  std::vector<Quad> r(d.r.begin(), d.r.end()), uff(n), ufb(n), u(n), y(n), e(n);
  for (std::size_t k = 0; k < n; ++k) {
    uff[k] = history(b, r, k, 0) - history(a, uff, k, 1);
    ufb[k] = (history(nc, e, k, 1) - history(dc, ufb, k, 1)) / dc[0];
    u[k] = uff[k] + ufb[k];
    y[k] = (history(a0, u, k, 0) - history(b0, y, k, 1)) / b0[0];
    e[k] = r[k] - y[k];
  }
  for (std::size_t k = 0; k < n; ++k) {
    d.u.push_back(static_cast<double>(u[k]));
    d.y.push_back(static_cast<double>(y[k]));
    d.e.push_back(static_cast<double>(e[k]));
  }
  return d;
}

// rational_regressor's columns (rational_estimator.hpp) with every filter in quad:
// psi_i (g y) / A and -phi_k w / A, g = Dc A / (Nc A + Dc B), w = e + (B / A) g y.
Eigen::MatrixXd quad_regressor(const RigConfig& c, const TaskData& d) {
  const auto& num = c.basis.functions();
  const auto& den = c.basis.denominator();
  const auto nb = static_cast<Eigen::Index>(num.size());
  const QuadPolynomial b = combined(num, d.theta, 0, 0), a = combined(den, d.theta, nb, 1);
  const QuadPolynomial nc = promoted(c.feedback.num()), dc = promoted(c.feedback.den());
  const std::vector<Quad> y(d.y.begin(), d.y.end()), e(d.e.begin(), d.e.end());
  const std::vector<Quad> gy = filtered(times(dc, a), plus(times(nc, a), times(dc, b)), y);
  const std::vector<Quad> fgy = filtered(b, a, gy);
  std::vector<Quad> w(e.size());
  for (std::size_t k = 0; k < e.size(); ++k) w[k] = e[k] + fgy[k];
  const QuadPolynomial one{1};
  const std::vector<Quad> xb = filtered(one, a, gy), xa = filtered(one, a, w);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(e.size()), c.theta0.size());
  for (Eigen::Index i = 0; i < out.cols(); ++i) {
    const bool numerator = i < nb;
    const std::vector<Quad> col =
        filtered(promoted(c.basis[static_cast<std::size_t>(i)].psi), one, numerator ? xb : xa);
    for (std::size_t k = 0; k < col.size(); ++k)
      out(static_cast<Eigen::Index>(k), i) = static_cast<double>(numerator ? col[k] : -col[k]);
  }
  return out;
}

double largest_relative_error(const Eigen::VectorXd& theta, const Eigen::VectorXd& theta0) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < theta.size(); ++i)
    worst = std::max(worst, std::abs(theta[i] - theta0[i]) / std::abs(theta0[i]));
  return worst;
}

TEST(RationalExactness, RegressorMatchesTheQuadReference) {
  // Formed as g y, / A and the FIR psi_i with a rounding to double between them, the snap
  // column was 6e-7 off (eps / (omega Ts)^4); one long double delta-operator filter per column
  // (rational_estimator.cpp): 1.4e-14 measured (the snap column), 7e-16 the others.
  const RigConfig c = noise_free();
  const TaskData d = quad_task(c, c.theta_init, 0);
  const Eigen::MatrixXd phi = rational_regressor(loop_model(c), d);
  const Eigen::MatrixXd reference = quad_regressor(c, d);
  for (Eigen::Index i = 0; i < phi.cols(); ++i) {
    const double error = (phi.col(i) - reference.col(i)).cwiseAbs().maxCoeff() /
                         reference.col(i).cwiseAbs().maxCoeff();
    std::printf("column %s: relative error %.2e\n",
                c.basis[static_cast<std::size_t>(i)].name.c_str(), error);
    EXPECT_LT(error, 1e-13) << c.basis[static_cast<std::size_t>(i)].name;
  }
}

TEST(RationalExactness, OneUpdateOnExactDataRecoversTheta0) {
  // The estimator's own share: on the quad loop's data (rounded to double once) one update from
  // the rigid-body theta_init lands within 1e-10 of theta0 for every instrument. Measured: ls,
  // m2 2.6e-13, prop 7.9e-13, opt 7.1e-14, m1 1.8e-11 (its Psi r correlates weakest with the
  // regressor). Before the regressor's long double filters: 4.6e-8 (m1 1.0e-6).
  const RigConfig c = noise_free();
  const LoopModel model = loop_model(c);
  const TaskData first = quad_task(c, c.theta_init, 0), second = quad_task(c, c.theta_init, 1);
  for (Method m : kPaperMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    const double error =
        largest_relative_error(estimate_update(model, est, first, &second).theta_next, c.theta0);
    std::printf("%s on quad data: largest relative error %.2e\n", method_name(m), error);
    EXPECT_LT(error, 1e-10) << method_name(m);
  }
}

TEST(RationalExactness, TheRigLoopIsExactAtTheta0) {
  // The rig's loop (controller and plant emulator, test::paper_task): at theta0 its e is what is
  // left of its rounding. Measured 1.7e-18 m on the 0.1 m move (7e-13 before the rational
  // controller and the plant ran from long double coefficients).
  const RigConfig c = noise_free();
  const TaskData d = test::paper_task(c, c.theta0, 0, 0);
  double e_max = 0.0;
  for (double v : d.e) e_max = std::max(e_max, std::abs(v));
  std::printf("rig loop: max |e(theta0)| %.2e m\n", e_max);
  EXPECT_LT(e_max, 1e-15);
}

TEST(RationalExactness, TheRigLoopMatchesTheQuadLoopAtThetaInit) {
  // At the rigid-body theta_init, far from theta0, the rig's loop against the quad loop. With
  // the plant in q^-1 (B's differences divided out, their remainder B(1) of the double psi_i
  // dropped: not the stage the basis defines) e was 3.5e-13 m off, and the first noise-free
  // update 4.3e-8 from theta0 (m1 2.1e-5); with the plant and Cff = B/A in delta, summed as the
  // estimator's model sums them (extended_delta.hpp), measured 3e-17 m.
  const RigConfig c = noise_free();
  const TaskData rig = test::paper_task(c, c.theta_init, 0, 0);
  const TaskData quad = quad_task(c, c.theta_init, 0);
  double de = 0.0;
  for (std::size_t k = 0; k < rig.e.size(); ++k) de = std::max(de, std::abs(rig.e[k] - quad.e[k]));
  std::printf("rig loop against quad loop at theta_init: max |de| %.2e m\n", de);
  EXPECT_LT(de, 1e-15);
}

// Noise-free updates of every instrument from theta_init on the rig's loop (test::paper_task:
// the controller and plant emulator the rig and ffrig-session run), each within 1e-9 of theta0,
// the first one included.
void expect_exact_updates(const RigConfig& c, const char* stage) {
  const LoopModel model = loop_model(c);
  for (Method m : kPaperMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    Eigen::VectorXd theta = c.theta_init;
    for (int update = 1; update <= 3; ++update) {
      const TaskData first = test::paper_task(c, theta, 2 * update, 0);
      const TaskData second = test::paper_task(c, theta, 2 * update + 1, 0);
      theta = estimate_update(model, est, first, &second).theta_next;
      const double error = largest_relative_error(theta, c.theta0);
      std::printf("%s, %s, update %d: largest relative error %.2e\n", stage, method_name(m), update,
                  error);
      EXPECT_LT(error, 1e-9) << stage << ", " << method_name(m) << ", update " << update;
    }
  }
}

TEST(RationalExactness, EveryInstrumentReachesTheta0OnTheRigLoop) {
  // Measured: update 1 ls, m2, prop, opt 3.4e-12 - 3.6e-12, m1 1.2e-11; updates 2 and 3 <= 2e-12.
  expect_exact_updates(noise_free(), "issue 25 stage");
}

TEST(RationalExactness, EveryInstrumentReachesTheta0OnTheExampleStage) {
  // examples/two_mass/stage.toml noise-free ([plant] form = "exact"). Measured: update 1 ls, m2,
  // prop, opt 4.2e-12, m1 1.8e-10; updates 2 and 3 <= 8e-12.
  const RigConfig c = load_rig_config(
      std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/stage.toml", {"noise.lambda=0"});
  expect_exact_updates(c, "examples/two_mass");
}

}  // namespace
}  // namespace ffrig
