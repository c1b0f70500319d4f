#include "ffrig/estimator.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <cstring>
#include <typeinfo>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/rig_config.hpp"
#include "same_update.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

// Every instrument of the table.
const std::vector<Method> kAllMethods = all_methods();

// Task data of the paper's loop: task `task` of `realization`, run with theta.
TaskData paper_task(const RigConfig& c, const Eigen::VectorXd& theta, std::int64_t task,
                    std::uint64_t realization = 0) {
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData d;
  run_task(ctrl, plant, theta, task, realization, d);
  return d;
}

Update update_from(const RigConfig& c, Method m, const Eigen::VectorXd& theta,
                   std::uint64_t realization = 0) {
  EstimatorConfig est = c.estimator;
  est.method = m;
  const TaskData first = paper_task(c, theta, 0, realization);
  if (m != Method::kMethod2) return estimate_update(loop_model(c), est, first);
  const TaskData second = paper_task(c, theta, 1, realization);
  return estimate_update(loop_model(c), est, first, &second);
}

TEST(Estimator, MethodNames) {
  for (Method m : kAllMethods) EXPECT_EQ(parse_method(method_name(m)), m);
  EXPECT_THROW(parse_method("iv"), ConfigError);
  EXPECT_EQ(tasks_per_update(Method::kMethod2), 2);
  EXPECT_EQ(tasks_per_update(Method::kProposed), 1);
}

TEST(Estimator, NoiseFreeUpdateOfEveryMethodLandsOnTheta0) {
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kNone;
  for (Method m : kAllMethods) {
    const Update u = update_from(c, m, c.theta_init);
    EXPECT_LT(test::max_relative_error(u.theta_next, c.theta0), 5e-9) << method_name(m);
    EXPECT_EQ(u.theta_prev, c.theta_init);
    EXPECT_EQ(u.samples, static_cast<long>(c.samples));
    EXPECT_LT(u.condition_number, 100.0);
    EXPECT_TRUE(u.bootstrap_converged) << method_name(m);
  }
}

TEST(Estimator, GeneralCriterionStillLandsOnTheta0WithoutNoise) {
  // Prefilter L, extra lagged instruments (n_z = 3 n_theta) and a non-identity W do not move
  // the noise-free solution: e_r = phi theta0^Delta holds sample by sample.
  RigConfig c = paper_setup();
  c.noise.model = NoiseModel::kNone;
  c.estimator.prefilter = TransferFunction(Polynomial({0.5}), Polynomial({1.0, -0.5}));
  c.estimator.instrument_lags = 2;
  c.estimator.weighting = Eigen::MatrixXd::Identity(6, 6);
  c.estimator.weighting(0, 0) = 3.0;
  for (Method m : {Method::kMethod1, Method::kProposed}) {
    const Update u = update_from(c, m, c.theta_init);
    // The prefiltered regressor's numerical floor (L phi through one more recursive filter).
    EXPECT_LT(test::max_relative_error(u.theta_next, c.theta0), 1e-7) << method_name(m);
  }
}

TEST(Estimator, SolveIvWithZEqualPhiIsLeastSquares) {
  // Independent check against Eigen's QR least squares on unscaled data, and the covariance
  // identity sigma^2 (phi^T phi)^-1 of least squares.
  const auto x1 = test::noise(400, 1), x2 = test::noise(400, 2), w = test::noise(400, 3);
  Eigen::MatrixXd phi(400, 2);
  Eigen::VectorXd e(400);
  for (int k = 0; k < 400; ++k) {
    phi(k, 0) = 1e6 * x1[k];
    phi(k, 1) = 1e-6 * (x2[k] + 0.3 * x1[k]);
    e(k) = phi(k, 0) * 2e-6 + phi(k, 1) * -5e5 + 0.1 * w[k];
  }
  const IvSolution s = solve_iv(phi, phi, e, Eigen::MatrixXd(), 1e10, {"p", "q"});
  const Eigen::VectorXd ls = phi.householderQr().solve(e);
  EXPECT_LT(test::max_relative_error(s.delta, ls), 1e-10);
  const Eigen::VectorXd res = e - phi * ls;
  const double sigma2 = res.squaredNorm() / 400.0;
  const Eigen::MatrixXd cov = sigma2 * (phi.transpose() * phi).inverse();
  EXPECT_LT(((s.covariance - cov).cwiseAbs().cwiseQuotient(cov.cwiseAbs())).maxCoeff(), 1e-8);
  EXPECT_NEAR(s.residual_rms, std::sqrt(sigma2), 1e-12);
}

TEST(Estimator, ResultDoesNotDependOnUnits) {
  // psi_s in other units (x 1e6) gives theta_s / 1e6 and the same condition number.
  RigConfig c = paper_setup();
  const Update base = update_from(c, Method::kProposed, c.theta_init);
  RigConfig scaled = c;
  scaled.basis = Basis({c.basis[0], {"s", c.basis[1].psi * 1e6}});
  Eigen::VectorXd theta = c.theta_init;
  theta[1] /= 1e6;
  scaled.theta0[1] /= 1e6;
  scaled.custom_plant = true_plant(c);
  scaled.plant_form = PlantForm::kCustom;
  const Update u = update_from(scaled, Method::kProposed, theta);
  EXPECT_NEAR(u.theta_next[0], base.theta_next[0], 1e-9 * 22);
  EXPECT_NEAR(u.theta_next[1] * 1e6, base.theta_next[1], 1e-8 * base.theta_next[1]);
  EXPECT_NEAR(u.condition_number, base.condition_number, 1e-6 * base.condition_number);
  EXPECT_NEAR(u.std[1] * 1e6, base.std[1], 1e-6 * base.std[1]);
}

TEST(Estimator, ProposedBootstrapReportsStepsAndItsCap) {
  RigConfig c = paper_setup();
  const Update u = update_from(c, Method::kProposed, c.theta_init);
  EXPECT_TRUE(u.bootstrap_converged);
  EXPECT_GE(u.bootstrap_steps, 2);
  EXPECT_LT(u.bootstrap_steps, c.estimator.bootstrap_max_steps);
  EXPECT_TRUE(u.warnings.empty());
  c.estimator.bootstrap_max_steps = 2;
  c.estimator.bootstrap_tolerance = 1e-300;
  const Update capped = update_from(c, Method::kProposed, c.theta_init);
  EXPECT_FALSE(capped.bootstrap_converged);
  EXPECT_EQ(capped.bootstrap_steps, 2);
  ASSERT_EQ(capped.warnings.size(), 1u);
  EXPECT_NE(capped.warnings[0].find("did not settle"), std::string::npos);
}

TEST(Estimator, ProposedBootstrapAtItsRoundingFloorHasSettled) {
  // A tolerance no step can meet (1e-300): the bootstrap runs to its cap, where its steps are
  // down to its rounding floor (measured: 9.7e-12 relative), far below 1e-3 std. That is
  // settled: no warning, and the iterate is the default tolerance's to within 1e-6 std.
  RigConfig c = paper_setup();
  const Update settled = update_from(c, Method::kProposed, c.theta_init);
  c.estimator.bootstrap_tolerance = 1e-300;
  const Update floor = update_from(c, Method::kProposed, c.theta_init);
  EXPECT_EQ(floor.bootstrap_steps, c.estimator.bootstrap_max_steps);
  EXPECT_TRUE(floor.bootstrap_converged);
  EXPECT_TRUE(floor.warnings.empty()) << floor.warnings.front();
  for (Eigen::Index i = 0; i < floor.theta_next.size(); ++i)
    EXPECT_LE(std::abs(floor.theta_next[i] - settled.theta_next[i]), 1e-6 * settled.std[i]) << i;
}

TEST(Estimator, BootstrapStepInStdBoundsTheStep) {
  // Hand-derived: entry 0 measured against |theta| (1 > 1e3 x 1e-4), entry 1 against 1e3 std.
  const Eigen::Vector2d theta_next(1.0, 1e-9), std(1e-4, 1e-6);
  EXPECT_DOUBLE_EQ(bootstrap_step_in_std(theta_next, std, 1e-8), 1e-8 * 1.0 / 1e-4);
  EXPECT_DOUBLE_EQ(bootstrap_step_in_std(Eigen::Vector2d(1e-2, 1e-9), std, 1e-8), 1e-8 * 1e3);
  EXPECT_EQ(bootstrap_step_in_std(theta_next, Eigen::Vector2d(1e-4, 0.0), 1e-8), INFINITY);
  // And it bounds bootstrap_change's step: a step of exactly `change` x the scale.
  const Eigen::Vector2d theta(0.9, 0.0), prev(0.1, 1e-9), delta(0.1 + 1e-9, 1e-9);
  const double change = bootstrap_change(theta, prev, delta, std);
  EXPECT_LE(std::abs(delta[0] - prev[0]) / std[0],
            bootstrap_step_in_std(theta + delta, std, change) * (1 + 1e-12));
}

// --- statistics over realizations (fixed seeds, tolerances from the sampling error) ---

struct Spread {
  Eigen::VectorXd mean, std, mean_data_std;
  double coverage_min = 1.0;  // smallest per-parameter coverage of the 95% intervals
};

Spread spread_of(const RigConfig& c, Method m, const Eigen::VectorXd& theta, int realizations) {
  const auto n = static_cast<Eigen::Index>(c.basis.size());
  Eigen::MatrixXd est(realizations, n);
  Eigen::VectorXd data_std = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd covered = Eigen::VectorXd::Zero(n);
  for (int l = 0; l < realizations; ++l) {
    const Update u = update_from(c, m, theta, static_cast<std::uint64_t>(l));
    est.row(l) = u.theta_next.transpose();
    data_std += u.std;
    for (Eigen::Index i = 0; i < n; ++i)
      covered[i] += (u.ci95_low[i] <= c.theta0[i] && c.theta0[i] <= u.ci95_high[i]);
  }
  Spread s;
  s.mean = est.colwise().mean().transpose();
  s.std = ((est.rowwise() - s.mean.transpose()).colwise().squaredNorm() / (realizations - 1))
              .cwiseSqrt()
              .transpose();
  s.mean_data_std = data_std / realizations;
  s.coverage_min = (covered / realizations).minCoeff();
  return s;
}

TEST(EstimatorStatistics, InstrumentalVariablesAreUnbiasedUnderNoise) {
  // m realizations of the first update from theta_init: the mean may differ from theta0 by
  // sampling error only, |mean - theta0| < 4 std / sqrt(m) (a 4-sigma bound at a fixed seed).
  const RigConfig c = paper_setup();
  const int m = 60;
  for (Method method : {Method::kMethod1, Method::kProposed, Method::kOptimal}) {
    const Spread s = spread_of(c, method, c.theta_init, m);
    for (Eigen::Index i = 0; i < 2; ++i)
      EXPECT_LT(std::abs(s.mean[i] - c.theta0[i]), 4.0 * s.std[i] / std::sqrt(m))
          << method_name(method) << " theta_" << c.basis[static_cast<std::size_t>(i)].name;
  }
}

TEST(EstimatorStatistics, ConfidenceIntervalsCoverAtTheNominalRate) {
  // At convergence (theta^j = theta0) the residual is the white eps: the data-based 95%
  // interval covers theta0 in 95% of the realizations, give or take the binomial sampling
  // error sqrt(0.95 * 0.05 / m); the data-based std matches the spread over realizations
  // within the sampling error of a std, 1/sqrt(2 (m - 1)).
  const RigConfig c = paper_setup();
  const int m = 200;
  const Spread s = spread_of(c, Method::kProposed, c.theta0, m);
  EXPECT_GT(s.coverage_min, 0.95 - 4.0 * std::sqrt(0.95 * 0.05 / m));
  const double tol = 4.0 / std::sqrt(2.0 * (m - 1));
  for (Eigen::Index i = 0; i < 2; ++i) EXPECT_NEAR(s.mean_data_std[i] / s.std[i], 1.0, tol) << i;
}

// --- errors: each typed, each named, no estimate ---

TEST(EstimatorErrors, ZeroReferenceIsIllConditioned) {
  RigConfig c = paper_setup();
  c.reference.moves = {};
  for (Method m : {Method::kLeastSquares, Method::kMethod1, Method::kProposed}) {
    try {
      update_from(c, m, c.theta_init);
      ADD_FAILURE() << method_name(m) << " returned an estimate for r = 0";
    } catch (const IllConditionedError& e) {
      EXPECT_NE(std::string(e.what()).find("does not excite"), std::string::npos) << e.what();
    }
  }
}

TEST(EstimatorErrors, NonFiniteDataNamesSignalAndSample) {
  const RigConfig c = paper_setup();
  TaskData d = paper_task(c, c.theta_init, 4);
  d.y[17] = NAN;
  try {
    estimate_update(loop_model(c), c.estimator, d);
    FAIL() << "no error for NaN";
  } catch (const NonFiniteDataError& e) {
    EXPECT_EQ(e.sample(), 17);
    EXPECT_EQ(e.signal(), "task 4 y");
    EXPECT_NE(std::string(e.what()).find("sample 17"), std::string::npos);
  }
  d = paper_task(c, c.theta_init, 4);
  d.e[5] = INFINITY;
  EXPECT_THROW(estimate_update(loop_model(c), c.estimator, d), NonFiniteDataError);
}

TEST(EstimatorErrors, MismatchedLengths) {
  const RigConfig c = paper_setup();
  TaskData d = paper_task(c, c.theta_init, 0);
  d.y.pop_back();
  EXPECT_THROW(estimate_update(loop_model(c), c.estimator, d), LengthMismatchError);
  d = paper_task(c, c.theta_init, 0);
  d.theta = Eigen::Vector3d(1, 2, 3);
  EXPECT_THROW(estimate_update(loop_model(c), c.estimator, d), LengthMismatchError);
}

TEST(EstimatorErrors, UnstableInverseLoopFilter) {
  // (Cfb + Cff(theta))^-1 has poles outside the unit circle for theta_s < 0.
  const RigConfig c = paper_setup();
  TaskData d = paper_task(c, c.theta_init, 0);
  d.theta = Eigen::Vector2d(16.0, -1e-5);
  try {
    estimate_update(loop_model(c), c.estimator, d);
    FAIL() << "no error for an unstable filter";
  } catch (const UnstableFilterError& e) {
    EXPECT_GT(e.max_pole_magnitude(), 1.0);
    EXPECT_NE(std::string(e.what()).find("(Cfb + Cff(theta))^-1"), std::string::npos);
  }
}

TEST(EstimatorErrors, MethodPrerequisites) {
  const RigConfig c = paper_setup();
  const TaskData d = paper_task(c, c.theta_init, 0);
  EstimatorConfig est;
  est.method = Method::kMethod2;
  EXPECT_THROW(estimate_update(loop_model(c), est, d), ConfigError);  // no second task
  const TaskData other = paper_task(c, c.theta0, 1);
  EXPECT_THROW(estimate_update(loop_model(c), est, d, &other), ConfigError);  // other theta
  est.method = Method::kOptimal;
  LoopModel no_plant{c.feedback, c.basis, std::nullopt};
  EXPECT_THROW(estimate_update(no_plant, est, d), ConfigError);
}

// --- batched updates: lane i is estimate_update of request i alone, bit for bit ---

using test::same_bits;

// The batch's answer for lane i against estimate_update on the request alone (fresh cache).
void expect_lane_is_alone(const LoopModel& model, const EstimatorConfig& est,
                          const UpdateRequest& request, const UpdateAttempt& lane,
                          const std::string& what) {
  ASSERT_TRUE(lane.update.has_value() != static_cast<bool>(lane.error)) << what;
  try {
    const Update alone = estimate_update(model, est, *request.task, request.second);
    ASSERT_TRUE(lane.update.has_value()) << what << ": the lane failed, alone it did not";
    test::expect_same_update(*lane.update, alone, what);
  } catch (const Error& alone) {
    ASSERT_TRUE(lane.error) << what << ": alone it threw " << alone.what();
    try {
      std::rethrow_exception(lane.error);
    } catch (const Error& e) {
      EXPECT_EQ(typeid(e), typeid(alone)) << what;
      EXPECT_STREQ(e.what(), alone.what()) << what;
    }
  }
}

struct BatchCase {
  std::vector<TaskData> first, second;
  std::vector<UpdateRequest> requests;
};

// A batch of 9 lanes: different theta (near and far from theta0, other realizations), one
// with NaN data, one with an unstable theta, one with a too-short signal.
BatchCase mixed_batch(const RigConfig& c) {
  BatchCase b;
  const Eigen::VectorXd thetas[] = {c.theta_init,
                                    c.theta0 * (1.0 + 1e-4),
                                    c.theta_init,
                                    Eigen::Vector2d(16.0, -1e-5),
                                    c.theta0,
                                    Eigen::Vector2d(30.0, 5e-5),
                                    c.theta_init,
                                    Eigen::Vector2d(21.0, 2e-5),
                                    c.theta0 * (1.0 - 3e-3)};
  const std::size_t n = std::size(thetas);
  for (std::size_t i = 0; i < n; ++i) {
    b.first.push_back(paper_task(c, thetas[i], 2 * i, i));
    b.second.push_back(paper_task(c, thetas[i], 2 * i + 1, i));
  }
  b.first[2].y[123] = NAN;      // bad data
  b.second[6].y[9] = INFINITY;  // bad second task (m2 only)
  b.first[7].e.pop_back();      // length mismatch
  for (std::size_t i = 0; i < n; ++i) b.requests.push_back({&b.first[i], &b.second[i]});
  return b;
}

TEST(EstimatorBatch, EveryLaneIsTheSingleUpdateBitForBit) {
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  const BatchCase b = mixed_batch(c);
  for (Method m : kAllMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    std::vector<UpdateAttempt> out(b.requests.size());
    EstimatorCache cache;
    estimate_updates(model, est, b.requests.data(), b.requests.size(), cache, out.data());
    EXPECT_TRUE(out[2].error) << method_name(m);
    EXPECT_TRUE(out[3].error) << method_name(m);
    EXPECT_TRUE(out[7].error) << method_name(m);
    EXPECT_TRUE(out[0].update) << method_name(m);
    for (std::size_t i = 0; i < out.size(); ++i)
      expect_lane_is_alone(model, est, b.requests[i], out[i],
                           std::string(method_name(m)) + " lane " + std::to_string(i));
    if (m == Method::kProposed) {  // the lanes really do stop after different step counts
      int lo = 1000, hi = 0;
      for (const auto& a : out)
        if (a.update)
          lo = std::min(lo, a.update->bootstrap_steps),
          hi = std::max(hi, a.update->bootstrap_steps);
      EXPECT_LT(lo, hi);
    }
  }
}

TEST(EstimatorBatch, SubBatchesAndTheGeneralCriterionGiveTheSameBits) {
  // Any batch composition: lanes 0..4 alone, in pairs, and with a prefilter, lags and W.
  RigConfig c = paper_setup();
  c.estimator.prefilter = TransferFunction(Polynomial({0.5}), Polynomial({1.0, -0.5}));
  c.estimator.instrument_lags = 1;
  const LoopModel model = loop_model(c);
  const BatchCase b = mixed_batch(c);
  for (Method m : {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed}) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    EstimatorCache cache;
    for (std::size_t start = 0; start + 2 <= 6; start += 2) {
      std::vector<UpdateAttempt> out(2);
      estimate_updates(model, est, b.requests.data() + start, 2, cache, out.data());
      for (std::size_t i = 0; i < 2; ++i)
        expect_lane_is_alone(model, est, b.requests[start + i], out[i],
                             std::string(method_name(m)) + " lane " + std::to_string(start + i));
    }
  }
}

TEST(EstimatorBatch, CacheFollowsAChangedReferenceAndLanesWithOtherReferences) {
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  TaskData a = paper_task(c, c.theta_init, 0);
  TaskData b = a;
  for (double& v : b.r) v *= 1.5;  // another reference, in the same batch
  EstimatorConfig est = c.estimator;
  est.method = Method::kMethod1;
  EstimatorCache cache;
  UpdateRequest req[] = {{&a, nullptr}, {&b, nullptr}, {&a, nullptr}};
  UpdateAttempt out[3];
  estimate_updates(model, est, req, 3, cache, out);
  for (int i = 0; i < 3; ++i) expect_lane_is_alone(model, est, req[i], out[i], std::to_string(i));
  a.r[100] += 1e-3;  // changed in place: the cache must notice
  estimate_updates(model, est, req, 1, cache, out);
  expect_lane_is_alone(model, est, req[0], out[0], "changed r");
  const Update reused = estimate_update_fast(model, est, a, nullptr, cache);
  EXPECT_TRUE(same_bits(reused.theta_next, out[0].update->theta_next));
}

TEST(EstimatorBatch, MissingTaskIsThatLanesConfigError) {
  const RigConfig c = paper_setup();
  const TaskData d = paper_task(c, c.theta_init, 0);
  UpdateRequest req[] = {{nullptr, nullptr}, {&d, nullptr}};
  UpdateAttempt out[2];
  EstimatorCache cache;
  estimate_updates(loop_model(c), c.estimator, req, 2, cache, out);
  EXPECT_THROW(std::rethrow_exception(out[0].error), ConfigError);
  EXPECT_TRUE(out[1].update.has_value());
}

}  // namespace
}  // namespace ffrig
