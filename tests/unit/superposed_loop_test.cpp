#include "ffrig/superposed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/session.hpp"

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

}  // namespace
}  // namespace ffrig
