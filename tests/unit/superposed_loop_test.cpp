#include "ffrig/superposed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "ffrig/closed_loop.hpp"
#include "ffrig/error_stats_fast.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/session.hpp"
#include "same_update.hpp"

namespace ffrig {
namespace {

struct Compared {
  double max_e_diff = 0.0;  // max |e_superposed - e_simulated| [m]
  double max_e = 0.0;       // max |e_simulated| [m]
};

// One task both ways: the rig's loop objects sample by sample, and superposition.
Compared compare_task(const RigConfig& c, const Eigen::VectorXd& theta, std::int64_t task,
                      std::uint64_t realization) {
  FeedbackFeedforwardController controller(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  TaskData simulated, superposed;
  run_task(controller, plant, theta, task, realization, simulated);
  SuperposedLoop loop(c);
  std::vector<double> noise;
  loop.unforced_error(realization, task, noise);
  loop.fill_task(theta, task, noise, superposed);
  EXPECT_EQ(superposed.r, simulated.r);
  EXPECT_EQ(superposed.theta, simulated.theta);
  EXPECT_EQ(superposed.task, task);
  Compared out;
  for (std::size_t k = 0; k < simulated.e.size(); ++k) {
    out.max_e_diff = std::max(out.max_e_diff, std::abs(superposed.e[k] - simulated.e[k]));
    out.max_e = std::max(out.max_e, std::abs(simulated.e[k]));
    // y = r - e on both sides, to the rounding of r.
    EXPECT_NEAR(superposed.y[k], simulated.y[k],
                1e-15 + std::abs(superposed.e[k] - simulated.e[k]));
  }
  return out;
}

// The tolerance is the simulated loop's own rounding, not superposition's: the plant's position
// integrator adds a rounding of up to eps/2 |y| in each of the N samples, and the superposed
// signals come from four such simulations (theta = 0 and one per basis function, then the
// task). 4 N eps max|r| (~5e-13 m here, 2e-5 of the noise) bounds it; measured: ~1.5e-13 m.
double rounding_bound(const RigConfig& c) {
  double r_max = 0.0;
  for (double v : reference_signal(c)) r_max = std::max(r_max, std::abs(v));
  return 4.0 * static_cast<double>(c.samples) * std::numeric_limits<double>::epsilon() * r_max;
}

TEST(SuperposedLoop, EqualsTheSimulatedLoopForThePapersNoise) {
  const RigConfig c = paper_setup();
  for (const Eigen::VectorXd& theta :
       {Eigen::VectorXd(c.theta_init), Eigen::VectorXd(c.theta0 * (1.0 + 1e-4))}) {
    const Compared d = compare_task(c, theta, 3, 7);
    RecordProperty("max_e_diff", std::to_string(d.max_e_diff));
    EXPECT_LT(d.max_e_diff, rounding_bound(c)) << "theta " << theta.transpose();
  }
}

TEST(SuperposedLoop, EqualsTheSimulatedLoopForEveryNoiseModel) {
  for (NoiseModel model : {NoiseModel::kNone, NoiseModel::kWhite, NoiseModel::kColoured}) {
    RigConfig c = paper_setup();
    c.noise.model = model;
    c.noise.h = TransferFunction(Polynomial({1.0, 0.5}), Polynomial({1.0, -0.9}));
    const Compared d = compare_task(c, c.theta0 * (1.0 - 3e-3), 2, 5);
    EXPECT_LT(d.max_e_diff, rounding_bound(c)) << "noise model " << static_cast<int>(model);
    if (model != NoiseModel::kNone) {
      EXPECT_GT(d.max_e, c.noise.lambda);  // the noise is there
    }
  }
}

TEST(SuperposedLoop, NoiseResponseIsTheTasksOwnStream) {
  const RigConfig c = paper_setup();
  SuperposedLoop loop(c);
  std::vector<double> a, b, again;
  loop.noise_response(4, 2, a);
  loop.noise_response(4, 3, b);
  loop.noise_response(4, 2, again);
  EXPECT_EQ(a, again);
  EXPECT_NE(a, b);
  double sum2 = 0.0;
  for (double v : a) sum2 += v * v;
  // RMS within 5 sampling sigmas (relative sigma of an RMS: 1/sqrt(2N)) of lambda.
  const double rms = std::sqrt(sum2 / static_cast<double>(a.size()));
  EXPECT_NEAR(rms / c.noise.lambda, 1.0, 5.0 / std::sqrt(2.0 * static_cast<double>(a.size())));
}

TEST(SuperposedLoop, RefusesDataThatDoNotFit) {
  const RigConfig c = paper_setup();
  SuperposedLoop loop(c);
  TaskData out;
  std::vector<double> short_noise(10, 0.0);
  EXPECT_THROW(loop.fill_task(c.theta0, 0, short_noise, out), LengthMismatchError);
  std::vector<double> noise(c.samples, 0.0);
  EXPECT_THROW(loop.fill_task(Eigen::VectorXd::Zero(3), 0, noise, out), LengthMismatchError);
}

// fill_task's one pass against the plain arithmetic, sample by sample: e = (e_unforced -
// theta_0 gain_0) - theta_1 gain_1 (gain_i = -e of a unit theta_i on a zero unforced error),
// y = r - e, and Filled's statistics against error_stats_fast: all with ==. N = 6003 exercises
// the samples after the last block of four.
TEST(SuperposedLoop, FillEqualsThePlainArithmeticAndKnowsItsStatistics) {
  RigConfig c = paper_setup();
  c.samples = 6003;
  SuperposedLoop loop(c);
  const std::size_t n = loop.samples();
  ASSERT_EQ(n, 6003u);
  const std::vector<double> zero(n, 0.0);
  std::vector<std::vector<double>> gain;
  for (Eigen::Index i = 0; i < c.theta0.size(); ++i) {
    TaskData unit;
    loop.fill_task(Eigen::VectorXd::Unit(c.theta0.size(), i), 0, zero, unit);
    std::vector<double> g(n);
    for (std::size_t k = 0; k < n; ++k) g[k] = -unit.e[k];
    gain.push_back(g);
  }
  std::vector<double> unforced;
  loop.unforced_error(3, 1, unforced);
  const Eigen::VectorXd theta = c.theta0 * (1.0 + 2e-3);
  TaskData out;
  const SuperposedLoop::Filled filled = loop.fill_task(theta, 1, unforced, out);
  ASSERT_EQ(out.e.size(), n);
  EXPECT_EQ(out.r, loop.reference());
  for (std::size_t k = 0; k < n; ++k) {
    double e = unforced[k];
    for (std::size_t i = 0; i < gain.size(); ++i)
      e -= theta[static_cast<Eigen::Index>(i)] * gain[i][k];
    ASSERT_TRUE(test::same_bits(out.e[k], e)) << "sample " << k;
    ASSERT_TRUE(test::same_bits(out.y[k], out.r[k] - e)) << "sample " << k;
  }
  EXPECT_TRUE(filled.finite);
  const ErrorStats want = error_stats_fast(out.e);
  EXPECT_TRUE(test::same_bits(filled.error.rms, want.rms));
  EXPECT_TRUE(test::same_bits(filled.error.max_abs, want.max_abs));

  // r already in place (the caller filled this buffer from this loop): the same data.
  TaskData again = out;
  const SuperposedLoop::Filled in_place = loop.fill_task(theta, 1, unforced, again, true);
  EXPECT_EQ(again.r, out.r);
  EXPECT_EQ(again.e, out.e);
  EXPECT_EQ(again.y, out.y);
  EXPECT_TRUE(in_place.finite);
}

TEST(SuperposedLoop, FillSeesNonFiniteSamples) {
  const RigConfig c = paper_setup();
  SuperposedLoop loop(c);
  std::vector<double> unforced;
  loop.unforced_error(0, 0, unforced);
  for (const double bad : {NAN, INFINITY, -INFINITY})
    for (const std::size_t k : {std::size_t{0}, std::size_t{17}, unforced.size() - 1}) {
      std::vector<double> u = unforced;
      u[k] = bad;
      TaskData out;
      EXPECT_FALSE(loop.fill_task(c.theta_init, 0, u, out).finite) << bad << " at " << k;
    }
  // A theta large enough that e overflows although every input is finite.
  TaskData out;
  EXPECT_FALSE(loop.fill_task(c.theta_init * 1e308, 0, unforced, out).finite);
}

// unforced_error = e_r(0) + noise_response, sample by sample (e_r(0): the unforced error of
// the same loop without noise).
TEST(SuperposedLoop, UnforcedErrorIsTheFreeErrorPlusTheNoiseResponse) {
  RigConfig c = paper_setup();
  SuperposedLoop loop(c);
  c.noise.model = NoiseModel::kNone;
  SuperposedLoop quiet(c);
  std::vector<double> unforced, noise, free;
  loop.unforced_error(5, 2, unforced);
  loop.noise_response(5, 2, noise);
  quiet.unforced_error(5, 2, free);
  ASSERT_EQ(unforced.size(), noise.size());
  for (std::size_t k = 0; k < unforced.size(); ++k)
    ASSERT_TRUE(test::same_bits(unforced[k], free[k] + noise[k])) << "sample " << k;
}

// The sessions' superposed path (fill statistics, finiteness seen by the fill, the loop's
// reference shared by the batch) against the reference estimator on the same task data and
// error_stats_fast, for every method, with ==.
TEST(SuperposedLoop, SessionsGiveTheReferencesUpdatesAndStatistics) {
  const RigConfig base = paper_setup();
  SuperposedLoop loop(base);
  for (const Method method : all_methods()) {
    RigConfig c = base;
    c.estimator.method = method;
    c.estimator.diagnostics.enabled = false;
    std::vector<std::unique_ptr<InProcessSession>> sessions;
    for (std::uint64_t l = 0; l < 3; ++l)
      sessions.push_back(std::make_unique<InProcessSession>(c, l));
    InProcessSession* ptrs[3];
    for (std::size_t l = 0; l < 3; ++l) ptrs[l] = sessions[l].get();
    const LoopModel model = loop_model(c);
    for (int round = 0; round < 4; ++round) {
      std::vector<std::vector<double>> unforced(3);
      const std::vector<double>* of[3];
      std::vector<TaskData> before(3);  // m2: the task before this one
      for (std::size_t l = 0; l < 3; ++l) {
        loop.unforced_error(l, sessions[l]->next_task(), unforced[l]);
        of[l] = &unforced[l];
        before[l] = sessions[l]->last_task();
      }
      TaskOutcome out[3];
      InProcessSession::run_next_tasks(ptrs, 3, loop, of, out);
      for (std::size_t l = 0; l < 3; ++l) {
        const std::string what = std::string(method_name(method)) + ", round " +
                                 std::to_string(round) + ", lane " + std::to_string(l);
        const TaskData& data = sessions[l]->last_task();
        const ErrorStats want = error_stats_fast(data.e);
        EXPECT_TRUE(test::same_bits(out[l].error.rms, want.rms)) << what;
        EXPECT_TRUE(test::same_bits(out[l].error.max_abs, want.max_abs)) << what;
        if (!out[l].update_due) continue;
        ASSERT_TRUE(out[l].update.has_value()) << what << ": " << out[l].estimator_error;
        const bool two = instrument(method).tasks == 2;
        const Update ref = two ? estimate_update(model, c.estimator, before[l], &data)
                               : estimate_update(model, c.estimator, data, nullptr);
        test::expect_same_update(*out[l].update, ref, what);
      }
    }
  }
}

}  // namespace
}  // namespace ffrig
