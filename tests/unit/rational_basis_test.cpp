// The rational basis Cff = B/A (issue 25): the denominator functions, the controller's filter,
// the exact plant and the config's [basis] denominator.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "alloc_counter.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/config_file.hpp"
#include "ffrig/controller.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

TEST(RationalBasis, DenominatorDifferenceIsDeltaWithoutItsConstantTerm) {
  const double Ts = 0.5;
  // delta^2 = (1 - 2 q^-1 + q^-2) / Ts^2 = [4, -8, 4]; without the constant: [0, -8, 4].
  EXPECT_EQ(denominator_difference("d2", 2, Ts).psi, Polynomial({0.0, -8.0, 4.0}));
  EXPECT_THROW(denominator_difference("d0", 0, Ts), ConfigError);
  // A constant term would make A's leading coefficient depend on theta.
  EXPECT_THROW(Basis({velocity_basis(Ts)}, {{"d", Polynomial({1.0, 2.0})}}), ConfigError);
  EXPECT_THROW(Basis({velocity_basis(Ts)}, {{"v", Polynomial({0.0, 2.0})}}), ConfigError);
  const Basis b({velocity_basis(Ts)}, {denominator_difference("d1", 1, Ts)});
  EXPECT_EQ(b.size(), 2u);
  EXPECT_EQ(b.names(), (std::vector<std::string>{"v", "d1"}));
  EXPECT_EQ(b[1].name, "d1");
  // A(theta) = 1 + theta_a (-q^-1 / Ts): [1, -2 theta_a].
  EXPECT_EQ(b.denominator_polynomial(Eigen::Vector2d(3.0, 0.25)), Polynomial({1.0, -0.5}));
  EXPECT_THROW(b.feedforward(Eigen::Vector2d(3.0, 0.25)), ConfigError);
}

TEST(RationalBasis, ADeltaPolynomialDenominatorIsExactlyInTheModelSet) {
  // B / (1 + a1 delta + a2 delta^2) = (B / c0) / (1 + (a1/c0) phi_1 + (a2/c0) phi_2).
  const double Ts = 0.1, a1 = 0.3, a2 = 0.02;
  const double c0 = 1.0 + a1 / Ts + a2 / (Ts * Ts);
  const Basis b({difference_basis("a", 2, Ts)},
                {denominator_difference("d1", 1, Ts), denominator_difference("d2", 2, Ts)});
  const Polynomial direct = Polynomial({1.0}) + difference_basis("", 1, Ts).psi * a1 +
                            difference_basis("", 2, Ts).psi * a2;
  const Polynomial a = b.denominator_polynomial(Eigen::Vector3d(1.0, a1 / c0, a2 / c0));
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(a[k], direct[k] / c0, 1e-15) << k;
}

TEST(RationalBasis, ControllerAppliesBOverAAsOneFilter) {
  // u_ff is B/A on r from rest, run in delta in long double (controller.hpp): against B/A in one
  // long double q^-1 filter, its difference is that filter's own rounding of B's cancelling
  // coefficients (measured 2.1e-10 of max |u_ff|); u_fb is Cfb e.
  const RigConfig c = test::two_mass_setup();
  validate(c);
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed, extended_plant(c));
  TaskData d;
  run_task(ctrl, plant, c.theta0, 0, 0, d);
  const auto u_ff = filter_signal_extended(c.basis.cff(c.theta0), d.r);
  const auto u_fb = filter_signal(c.feedback, d.e);
  double scale = 0.0, worst = 0.0;
  for (double v : u_ff) scale = std::max(scale, std::abs(v));
  for (std::size_t k = 0; k < d.r.size(); ++k)
    worst = std::max(worst, std::abs(d.u[k] - (u_ff[k] + u_fb[k])));
  std::printf("controller: max |u - (B/A r + Cfb e)| = %.2e of max |u_ff|\n", worst / scale);
  EXPECT_LT(worst, 1e-9 * scale);
}

TEST(RationalBasis, ExactPlantIsTheInverseOfCffAtTheta0) {
  RigConfig c = test::two_mass_setup();
  c.noise.model = NoiseModel::kNone;
  double rms_init = 0.0, max_exact = 0.0;
  const TaskData init = test::paper_task(c, c.theta_init, 0, 0);
  const TaskData exact = test::paper_task(c, c.theta0, 0, 0);
  for (std::size_t k = 0; k < init.e.size(); ++k) {
    rms_init += init.e[k] * init.e[k];
    max_exact = std::max(max_exact, std::abs(exact.e[k]));
  }
  rms_init = std::sqrt(rms_init / static_cast<double>(init.e.size()));
  // The rigid-body feedforward leaves the anti-resonance's error; Cff(theta0) leaves the double
  // loop's rounding (~1e-8 of it: Cff's snap coefficients ~3e7 cancel to u ~ 100 N).
  EXPECT_GT(rms_init, 1e-7);
  EXPECT_LT(max_exact, 1e-7 * rms_init);
}

TEST(RationalBasis, UnstableDenominatorIsNeverApplied) {
  const RigConfig c = test::two_mass_setup();
  FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
  Eigen::VectorXd theta = c.theta0;
  theta[4] = -theta[4];  // A = 1 - |theta_d2| phi_2 ...: a root outside the unit circle
  try {
    ctrl.begin_task(theta);
    FAIL() << "an unstable A(theta) was applied";
  } catch (const UnstableFilterError& e) {
    EXPECT_GE(e.max_pole_magnitude(), 1.0);
  }
}

TEST(RationalBasis, ControllerAllocatesNothingPerTaskOrSample) {
  // B/A's state is carried through the task in the filter built at construction.
  const RigConfig c = test::two_mass_setup();
  FeedbackFeedforwardController controller(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed, extended_plant(c));
  double sink = 0.0;
  rig::begin_counting_allocations();
  for (int task = 0; task < 2; ++task) {
    controller.begin_task(task == 0 ? c.theta_init : c.theta0);
    plant.begin_task(static_cast<std::uint64_t>(task));
    while (!controller.task_done()) {
      controller.measure(plant.respond(controller.control()));
      sink += controller.last().e;
    }
  }
  EXPECT_EQ(rig::end_counting_allocations(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(RationalBasis, ConfigReadsTheDenominator) {
  const std::string text = R"(
[basis]
functions = [{ name = "a", difference = 2 }, { name = "s", difference = 4 }]
denominator = [{ name = "d2", difference = 2 }, { name = "dc", coefficients = [0.0, 1e-3] }]
[plant]
theta0 = [22.0, 3e-5, 0.0, 0.0]
[tuning]
theta_init = [16.0, 1e-5, 0.0, 0.0]
)";
  const RigConfig c = parse_rig_config(text, "rational.toml");
  ASSERT_TRUE(c.basis.rational());
  EXPECT_EQ(c.basis.names(), (std::vector<std::string>{"a", "s", "d2", "dc"}));
  EXPECT_EQ(c.basis.denominator()[0].psi, denominator_difference("d2", 2, c.Ts).psi);
  EXPECT_EQ(c.basis.denominator()[1].psi, Polynomial({0.0, 1e-3}));
  const std::string bad = R"(
[basis]
denominator = [{ name = "d0", difference = 0 }]
)";
  EXPECT_THROW(parse_rig_config(bad, "bad.toml"), ConfigError);
}

}  // namespace
}  // namespace ffrig
