// The residual's noise colour in the covariance of a rational update (issue 25; rational_model_
// set.hpp, robust_covariance.hpp) over realizations of the two-mass stage of two_mass_setup.hpp,
// at the first update (from the rigid-body theta_init) and at an update from theta0:
// - noise whose colour at the error is an AR(1), S H = 1 / (1 - 0.8 q^-1), with S H = 1 stated
//   and [tuning] noise_max_order = 20: the AR colour is fitted (order >= 1 every time) and the
//   95 % intervals cover 95 % within the binomial error; without the fit (noise_max_order = 0)
//   they do not (the white sandwich misses the colour's low-frequency power, ~25x);
// - coloured v = H eps with an AR H stated ([noise] model = "coloured"): the stated colour's
//   sandwich covers, and the fitted order is reported in the update.
// Label slow (its own binary): about a minute.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>

#include "ffrig/filter.hpp"
#include "ffrig/random.hpp"
#include "ffrig/rational_estimator.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

constexpr int kRealizations = 300;

TransferFunction ar1() { return TransferFunction(Polynomial({1.0}), Polynomial({1.0, -0.8})); }

// The task of `clean` (run noise-free) with S H eps = ar1() eps at the error: e - c eps, y + c eps
// and the plant input's Cfb part with it (y = P u + v with v = S^-1 c eps).
TaskData with_ar_error_noise(const RigConfig& c, const TaskData& clean, std::uint64_t seed) {
  GaussianSource g(seed);
  std::vector<double> eps(clean.samples());
  for (double& v : eps) v = c.noise.lambda * g.next();
  const std::vector<double> ce = filter_signal(ar1(), eps);
  const std::vector<double> cfb_ce = filter_signal(c.feedback, ce);
  TaskData d = clean;
  for (std::size_t k = 0; k < d.samples(); ++k) {
    d.e[k] -= ce[k];
    d.y[k] += ce[k];
    if (k < d.u.size()) d.u[k] -= cfb_ce[k];
  }
  return d;
}

struct Coverage {
  Eigen::VectorXd covered;
  int min_noise_order = 1 << 30;
};

template <class TaskOf>
Coverage coverage(const RigConfig& c, const EstimatorConfig& est, const TaskOf& task_of) {
  const LoopModel model = loop_model(c);
  Coverage out{Eigen::VectorXd::Zero(c.theta0.size())};
  for (int l = 0; l < kRealizations; ++l) {
    const Update u = estimate_update(model, est, task_of(static_cast<std::uint64_t>(l)));
    out.min_noise_order = std::min(out.min_noise_order, u.noise_order);
    for (Eigen::Index i = 0; i < c.theta0.size(); ++i)
      out.covered[i] += (u.ci95_low[i] <= c.theta0[i] && c.theta0[i] <= u.ci95_high[i]) /
                        static_cast<double>(kRealizations);
  }
  // The numbers behind the docs (docs/rational.md), one line per case.
  std::printf("%s noise_max_order %d: coverage %s, AR order >= %d\n", method_name(est.method),
              est.noise_max_order,
              fmt::format("{:.3f}", fmt::join(out.covered.data(),
                                              out.covered.data() + out.covered.size(), " "))
                  .c_str(),
              out.min_noise_order);
  return out;
}

// Two methods x two starts x five parameters; z from Bonferroni over them.
const double kTolerance = test::bonferroni_z(2 * 2 * 5) * std::sqrt(0.95 * 0.05 / kRealizations);

TEST(RationalNoiseColourMonteCarlo, AnArColourWithSH1StatedIsFittedAndTheIntervalsCover) {
  RigConfig c = test::two_mass_setup();
  RigConfig noise_free = c;
  noise_free.noise.model = NoiseModel::kNone;
  EstimatorConfig est = c.estimator;
  est.noise_max_order = 20;
  for (const Eigen::VectorXd& theta : {c.theta_init, c.theta0}) {
    const TaskData clean = test::paper_task(noise_free, theta, 0, 0);
    const auto task_of = [&](std::uint64_t l) {
      return with_ar_error_noise(c, clean, 0x5eed0000u + l);
    };
    for (Method method : {Method::kMethod1, Method::kProposed}) {
      est.method = method;
      const Coverage s = coverage(c, est, task_of);
      EXPECT_GE(s.min_noise_order, 1) << method_name(method);
      for (Eigen::Index i = 0; i < theta.size(); ++i)
        EXPECT_NEAR(s.covered[i], 0.95, kTolerance)
            << method_name(method) << " theta_" << c.basis[static_cast<std::size_t>(i)].name
            << " from " << (theta == c.theta0 ? "theta0" : "theta_init");
    }
  }
  // The power of the check: the white sandwich (no fit) under-covers by far.
  est.method = Method::kMethod1;
  est.noise_max_order = 0;
  const TaskData clean = test::paper_task(noise_free, c.theta0, 0, 0);
  const Coverage white = coverage(
      c, est, [&](std::uint64_t l) { return with_ar_error_noise(c, clean, 0x5eed0000u + l); });
  EXPECT_LT(white.covered.minCoeff(), 0.8) << white.covered.transpose();
}

TEST(RationalNoiseColourMonteCarlo, ColouredVWithAnArHStatedCovers) {
  RigConfig c = test::two_mass_setup();
  c.noise.model = NoiseModel::kColoured;
  c.noise.h = ar1();
  EstimatorConfig est = c.estimator;
  est.noise_model = NoiseModel::kColoured;
  est.noise_filter = ar1();
  est.noise_max_order = 20;  // [noise] model = "coloured" sets it (config_keys.cpp)
  for (const Eigen::VectorXd& theta : {c.theta_init, c.theta0})
    for (Method method : {Method::kMethod1, Method::kProposed}) {
      est.method = method;
      const Coverage s =
          coverage(c, est, [&](std::uint64_t l) { return test::paper_task(c, theta, 0, l); });
      EXPECT_GE(s.min_noise_order, 1) << method_name(method);  // S H is coloured: reported
      for (Eigen::Index i = 0; i < theta.size(); ++i)
        EXPECT_NEAR(s.covered[i], 0.95, kTolerance)
            << method_name(method) << " theta_" << c.basis[static_cast<std::size_t>(i)].name
            << " from " << (theta == c.theta0 ? "theta0" : "theta_init");
    }
}

}  // namespace
}  // namespace ffrig
