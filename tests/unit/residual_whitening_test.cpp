// The residual whitened by its known colour (residual_whitening.hpp): hand-derived cases (the
// identity, an AR(1) sequence whitened by its own filter, the covariance's colour undone), and on
// the closed loop's own data the whitened residual is the loop's eps, whatever theta^Delta is.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ffrig/closed_loop.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/residual_whitening.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

double rms(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v * v;
  return std::sqrt(s / static_cast<double>(x.size()));
}

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

RigConfig own_stage(const std::vector<std::string>& overrides = {}) {
  return load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/own_stage/stage.toml",
                         overrides);
}

// A loop with no feedback and the basis psi = 1: G = H Cff(theta^{j+1}) / Cff(theta^j) = H at
// theta^{j+1} = theta^j, so the whitening is H^-1 alone (by hand).
LoopModel bare_model() {
  LoopModel m;
  m.feedback = TransferFunction(Polynomial({0.0}), Polynomial({1.0}));
  m.basis = Basis({BasisFunction{"one", Polynomial({1.0})}});
  return m;
}

TEST(ResidualWhitening, AnAr1SequenceWhitenedByItsKnownFilterIsTheWhiteSequence) {
  // x(t) = 0.9 x(t - 1) + eps(t), i.e. x = H eps with H = 1 / (1 - 0.9 q^-1).
  const std::vector<double> eps = test::noise(5000, 7);
  std::vector<double> x(eps.size());
  for (std::size_t t = 0; t < x.size(); ++t) x[t] = eps[t] + (t ? 0.9 * x[t - 1] : 0.0);
  const TransferFunction h(Polynomial({1.0}), Polynomial({1.0, -0.9}));
  const Eigen::VectorXd theta = Eigen::VectorXd::Constant(1, 2.0);
  const std::vector<double> w =
      whiten_sequence(bare_model(), NoiseModel::kColoured, h, theta, theta, x);
  EXPECT_LT(max_abs_difference(w, eps), 1e-12);
}

TEST(ResidualWhitening, WithNoUpdateAndTheInverseSensitivityModelItIsTheIdentity) {
  // S H = 1 and theta^{j+1} = theta^j: G = (Cfb + Cff(theta^j)) / (Cfb + Cff(theta^j)) = 1.
  const RigConfig c = paper_setup();
  const std::vector<double> x = test::noise(3000, 3);
  const std::vector<double> w = whiten_sequence(loop_model(c), NoiseModel::kInverseSensitivity,
                                                TransferFunction{}, c.theta_init, c.theta_init, x);
  EXPECT_LT(max_abs_difference(w, x), 1e-9 * rms(x));
}

// The covariance's filter h c (estimator.hpp, coloured_residual_filter_applied and
// residual_filter_applied) followed by the whitening gives back the white input: the two are
// one filter and its inverse, at the first update (theta^j far from theta^{j+1}) too.
void expect_undoes_the_covariances_colour(const RigConfig& c, NoiseModel noise,
                                          const TransferFunction& h) {
  const LoopModel model = loop_model(c);
  const Eigen::VectorXd theta = c.theta_init, next = c.theta0;
  const TransferFunction g = inverse_loop_filter(model, theta);
  const std::vector<double> eps = test::noise(4000, 11);
  std::vector<double> coloured;
  if (sensitivity_coloured(noise))
    coloured_residual_filter_applied(model.basis, g, TransferFunction{}, h, next, eps, coloured);
  else
    residual_filter_applied(model.basis, g, TransferFunction{}, next - theta, eps, coloured);
  const std::vector<double> w = whiten_sequence(model, noise, h, theta, next, coloured);
  EXPECT_LT(max_abs_difference(w, eps), 1e-6) << "rms of the coloured input " << rms(coloured);
}

TEST(ResidualWhitening, UndoesTheCovariancesColourForEveryNoiseModel) {
  expect_undoes_the_covariances_colour(paper_setup(), NoiseModel::kInverseSensitivity, {});
  expect_undoes_the_covariances_colour(own_stage(), NoiseModel::kWhite, {});
  expect_undoes_the_covariances_colour(
      own_stage(), NoiseModel::kColoured,
      TransferFunction(Polynomial({1.0, 0.5}), Polynomial({1.0, -0.9})));
}

// On the loop's own data the whitened residual is -eps less its part along n_theta regressors:
// ||w + eps|| ~ sqrt(n_theta) lambda against ||eps|| ~ sqrt(N) lambda, at the true update and at
// a wrong one alike (the projection takes out the estimate's error; only the filter at
// theta^{j+1} moves, by the relative error of theta).
void expect_eps_recovered(const RigConfig& c) {
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  const std::size_t n = ctrl.samples_per_task();
  TaskData d;
  d.theta = c.theta_init;
  d.r.resize(n), d.y.resize(n), d.e.resize(n);
  std::vector<double> eps(n);
  ctrl.begin_task(d.theta);
  plant.begin_task(0, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const double y = plant.respond(ctrl.control());
    eps[k] = plant.last_eps();
    ctrl.measure(y);
    d.r[k] = ctrl.last().r, d.y[k] = ctrl.last().y, d.e[k] = ctrl.last().e;
  }
  const LoopModel model = loop_model(c);
  const Eigen::VectorXd truth = c.theta0 - c.theta_init;
  const Eigen::VectorXd wrong = truth * (1.0 + 1e-4);
  const double bound = 4.0 * std::sqrt(static_cast<double>(c.theta0.size())) * c.noise.lambda;
  for (const Eigen::VectorXd& delta : {truth, wrong}) {
    const std::vector<double> w =
        whitened_residual(model, c.estimator.noise_model, c.estimator.noise_filter, d, delta);
    std::vector<double> sum(n);
    for (std::size_t k = 0; k < n; ++k) sum[k] = w[k] + eps[k];
    EXPECT_LT(rms(sum) * std::sqrt(static_cast<double>(n)), bound);
    EXPECT_NEAR(rms(w) / c.noise.lambda, 1.0, 4.0 / std::sqrt(2.0 * static_cast<double>(n)));
  }
}

TEST(ResidualWhitening, OnTheLoopsDataItIsEpsForEveryNoiseModelAtTheFirstUpdate) {
  expect_eps_recovered(paper_setup());
  expect_eps_recovered(own_stage());
  expect_eps_recovered(
      own_stage({"noise.model=\"coloured\"", "noise.h_num=[1.0, 0.5]", "noise.h_den=[1.0, -0.9]"}));
}

}  // namespace
}  // namespace ffrig
