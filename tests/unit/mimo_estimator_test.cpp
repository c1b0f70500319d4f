// The multi-axis IV update (mimo_estimator.hpp): one axis is the SISO estimator bit for bit,
// the stacked relation on one axis gives the SISO bits where it forms the same z, a decoupled
// two-axis stage gives the two SISO updates, and without noise every instrument recovers every
// entry of the coupled stage, the coupling entries included.
#include <gtest/gtest.h>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "mimo_setup.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

const Method kAll[] = {Method::kLeastSquares, Method::kMethod1, Method::kMethod2, Method::kProposed,
                       Method::kOptimal};

struct OneAxis {
  RigConfig c = paper_setup();
  MimoLoopModel model;
  OneAxis() {
    model.feedback = {c.feedback};
    model.cff = CffStructure(1, {{0, 0, c.basis}});
    model.true_plant = std::vector<TransferFunction>{true_plant(c)};
  }
  MimoTaskData task(std::int64_t id, std::uint64_t realization) const {
    MimoLoop loop(*model.true_plant, model, MimoNoise{c.noise.model, {c.noise.lambda}, {}},
                  {reference_signal(c)}, c.seed);
    MimoTaskData d;
    loop.run_task(c.theta_init, id, realization, d);
    return d;
  }
};

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         test::same_bits(a.data(), b.data(), static_cast<std::size_t>(a.size()));
}

// Every instrument on three realizations of the paper's loop run as a one-axis stage:
// check(method, the MIMO update, the SISO update on the same data).
template <typename Check>
void against_siso(bool stacked, int noise_max_order, const Check& check) {
  const OneAxis s;
  const LoopModel siso = loop_model(s.c);
  for (std::uint64_t realization : {0u, 2u, 9u}) {
    const MimoTaskData first = s.task(0, realization), second = s.task(1, realization);
    const TaskData t1 = siso_task(first), t2 = siso_task(second);
    for (Method method : kAll) {
      EstimatorConfig est = s.c.estimator;
      est.method = method;
      if (noise_max_order >= 0) est.noise_max_order = noise_max_order;
      const MimoUpdate m = stacked ? estimate_mimo_update_stacked(s.model, est, first, &second)
                                   : estimate_mimo_update(s.model, est, first, &second);
      check(method, m.update, estimate_update(siso, est, t1, &t2));
    }
  }
}

TEST(MimoEstimator, OneAxisIsTheSisoEstimatorBitForBit) {
  against_siso(false, -1, [](Method method, const Update& m, const Update& u) {
    EXPECT_TRUE(same(m.theta_next, u.theta_next)) << method_name(method);
    EXPECT_TRUE(same(m.covariance, u.covariance)) << method_name(method);
  });
}

TEST(MimoEstimator, StackedRelationOnOneAxisGivesTheSisoBits) {
  // ls, m1 and m2 form the SISO z through the MIMO code: the same bits (the AR colour, which
  // the stacked relation does not fit, off). prop and opt form the same z another way
  // (psi g y^ for psi G_b r, psi g y0 for psi S P r): equal to rounding.
  against_siso(true, 0, [](Method method, const Update& m, const Update& u) {
    if (method == Method::kProposed || method == Method::kOptimal) {
      EXPECT_LT(test::max_relative_error(m.theta_next, u.theta_next), 1e-9) << method_name(method);
      EXPECT_LT(test::max_relative_error(m.std, u.std), 1e-6) << method_name(method);
    } else {
      EXPECT_TRUE(same(m.theta_next, u.theta_next)) << method_name(method);
      EXPECT_TRUE(same(m.covariance, u.covariance)) << method_name(method);
    }
  });
}

TEST(MimoEstimator, DecoupledStageGivesTheTwoSisoUpdates) {
  // A diagonal Cff on a diagonal stage: the stacked solve separates into the axes' SISO
  // solves, and each axis's noise level and covariance block are the SISO ones.
  const test::HDrive h = test::hdrive(false);
  const MimoTaskData first = test::hdrive_task(h, h.theta_init, 0, 4);
  const MimoTaskData second = test::hdrive_task(h, h.theta_init, 1, 4);
  for (Method method : kAll) {
    EstimatorConfig est;
    est.method = method;
    est.noise_max_order = 0;
    const MimoUpdate m = estimate_mimo_update(h.model, est, first, &second);
    for (std::size_t c = 0; c < 2; ++c) {
      const auto seg = static_cast<Eigen::Index>(2 * c);
      LoopModel siso;
      siso.feedback = h.model.feedback[c * 3];
      siso.basis = h.model.cff.entries()[c].basis;
      siso.true_plant = (*h.model.true_plant)[c * 3];
      TaskData t1, t2;
      for (auto [t, d] : {std::pair<TaskData*, const MimoTaskData*>{&t1, &first}, {&t2, &second}}) {
        t->task = d->task;
        t->theta = d->theta.segment(seg, 2);
        t->r = d->r[c];
        t->y = d->y[c];
        t->e = d->e[c];
      }
      const Update u = estimate_update(siso, est, t1, &t2);
      // opt's z is psi g y0 with y0 from the simulated loop (double), the SISO psi S P r
      // filtered at once: equal to the loop's rounding.
      const bool opt = method == Method::kOptimal;
      EXPECT_LT(test::max_relative_error(m.update.theta_next.segment(seg, 2), u.theta_next),
                opt ? 1e-7 : 1e-8)
          << method_name(method) << " axis " << c;
      EXPECT_LT(test::max_relative_error(
                    m.update.covariance.block(seg, seg, 2, 2).diagonal().cwiseSqrt(), u.std),
                opt ? 1e-4 : 1e-5)
          << method_name(method) << " axis " << c;
      EXPECT_NEAR(m.lambda_hat[c] / u.lambda_hat, 1.0, 1e-8) << method_name(method);
    }
    EXPECT_LT(m.update.covariance.block(0, 2, 2, 2).norm(),
              1e-12 * m.update.covariance.diagonal().norm());
  }
}

// One noise-free update from `start` lands on theta0 with every instrument.
void expect_noise_free_recovery(const test::HDrive& h, const Eigen::VectorXd& start) {
  const MimoTaskData first = test::hdrive_task(h, start, 0, 0, false);
  const MimoTaskData second = test::hdrive_task(h, start, 1, 0, false);
  for (Method method : kAll) {
    EstimatorConfig est;
    est.method = method;
    const MimoUpdate m = estimate_mimo_update(h.model, est, first, &second);
    EXPECT_LT(test::max_relative_error(m.update.theta_next, h.theta0), 1e-8)
        << method_name(method) << " from " << start.transpose();
  }
}

TEST(MimoEstimator, NoiseFreeUpdateRecoversEveryEntryWithEveryInstrument) {
  // From theta_init (no coupling yet: G diagonal) and from a theta with coupling (G full), the
  // coupling entries included.
  const test::HDrive h = test::hdrive();
  expect_noise_free_recovery(h, h.theta_init);
  expect_noise_free_recovery(h, 0.8 * h.theta0);
}

TEST(MimoEstimator, NoiseFreeUpdateRecoversAThreeAxisStage) {
  const test::HDrive s = test::three_axis();
  expect_noise_free_recovery(s, s.theta_init);
  expect_noise_free_recovery(s, 0.9 * s.theta0);
}

TEST(MimoEstimator, NamesWhatIsWrongWithARequest) {
  const test::HDrive h = test::hdrive();
  MimoTaskData t = test::hdrive_task(h, h.theta_init, 3, 0);
  EstimatorConfig est;
  est.method = Method::kMethod2;
  EXPECT_THROW(estimate_mimo_update(h.model, est, t), ConfigError);
  est.method = Method::kOptimal;
  MimoLoopModel blind = h.model;
  blind.true_plant.reset();
  EXPECT_THROW(estimate_mimo_update(blind, est, t), ConfigError);
  est.method = Method::kMethod1;
  MimoTaskData short_theta = t;
  short_theta.theta = Eigen::VectorXd::Zero(5);
  EXPECT_THROW(estimate_mimo_update(h.model, est, short_theta), LengthMismatchError);
  // Coupling entries larger than the masses allow (a[x,y] a[y,x] > a[x,x] a[y,y]): the loop
  // filter through them is unstable, and the update is refused before any filtering.
  MimoTaskData wild = t;
  wild.theta[2] = wild.theta[3] = 40.0;
  EXPECT_THROW(estimate_mimo_update(h.model, est, wild), UnstableFilterError);
  t.y[1][17] = NAN;
  try {
    estimate_mimo_update(h.model, est, t);
    FAIL() << "a NaN in axis 1's y was accepted";
  } catch (const NonFiniteDataError& e) {
    EXPECT_EQ(e.sample(), 17);
    EXPECT_NE(e.signal().find("axis 1 y"), std::string::npos) << e.signal();
  }
}

TEST(MimoEstimator, TableIAnalogueExistsForTheUnbiasedNoiseFreeInstruments) {
  const test::HDrive h = test::hdrive();
  const TheoryPoint at{h.theta0, h.theta0, h.theta0};
  EXPECT_FALSE(
      mimo_asymptotic_covariance(Method::kLeastSquares, h.model, h.reference, h.noise.lambda, at));
  EXPECT_FALSE(
      mimo_asymptotic_covariance(Method::kMethod2, h.model, h.reference, h.noise.lambda, at));
  for (Method method : {Method::kMethod1, Method::kProposed, Method::kOptimal}) {
    const auto p = mimo_asymptotic_covariance(method, h.model, h.reference, h.noise.lambda, at);
    ASSERT_TRUE(p.has_value());
    EXPECT_TRUE((p->diagonal().array() > 0.0).all()) << method_name(method);
  }
  // opt is the optimal instrument: no entry's variance below it.
  const auto opt =
      *mimo_asymptotic_covariance(Method::kOptimal, h.model, h.reference, h.noise.lambda, at);
  const auto m1 =
      *mimo_asymptotic_covariance(Method::kMethod1, h.model, h.reference, h.noise.lambda, at);
  EXPECT_TRUE((opt.diagonal().array() <= m1.diagonal().array() * (1 + 1e-9)).all());
}

}  // namespace
}  // namespace ffrig
