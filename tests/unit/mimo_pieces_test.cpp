// The two halves of the multi-axis loop the rig runs in its processes (issue 26): one
// MimoAxisController per axis (ffrig-controller --axis) and the coupled MimoPlant (ffrig-plant).
// Stepped by hand, axis by axis as the processes do (each controller closing its sample with its
// own y), they give MimoLoop's task bit for bit; with one axis they are today's controller and
// PlantEmulator.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "ffrig/controller.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_axis_controller.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/mimo_plant.hpp"
#include "mimo_setup.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

// The rig's order: every controller's u(k), the plant's step, each controller its own y(k).
MimoTaskData by_processes(const test::HDrive& h, const Eigen::VectorXd& theta, std::int64_t task,
                          std::uint64_t realization) {
  const std::size_t n = h.model.axes();
  std::vector<MimoAxisController> axes;
  for (std::size_t a = 0; a < n; ++a) {
    axes.emplace_back(h.model, a, h.reference);
    EXPECT_TRUE(axes.back().decentralised());
    axes.back().begin_task(axes.back().row_theta(theta));
  }
  MimoPlant plant(*h.model.true_plant, h.model.feedback, h.noise, h.seed);
  plant.begin_task(static_cast<std::uint64_t>(task), realization);
  MimoTaskData d;
  for (auto* v : {&d.r, &d.u, &d.y, &d.e}) v->assign(n, std::vector<double>(h.samples));
  std::vector<double> u(n), y(n);
  for (std::size_t k = 0; k < h.samples; ++k) {
    for (std::size_t a = 0; a < n; ++a) u[a] = axes[a].control();
    plant.step(u.data(), y.data());
    for (std::size_t a = 0; a < n; ++a) {
      axes[a].measure(y[a]);
      const ServoSample& s = axes[a].last();
      EXPECT_EQ(s.k, static_cast<long>(k));
      d.r[a][k] = s.r;
      d.u[a][k] = s.u;
      d.y[a][k] = s.y;
      d.e[a][k] = s.e;
    }
  }
  return d;
}

TEST(MimoPieces, AxisControllersAndPlantAreTheLoopBitForBit) {
  for (const test::HDrive& h : {test::hdrive(), test::three_axis()}) {
    const MimoTaskData loop = test::hdrive_task(h, 0.9 * h.theta0, 3, 2);
    const MimoTaskData rig = by_processes(h, 0.9 * h.theta0, 3, 2);
    for (std::size_t a = 0; a < h.model.axes(); ++a) {
      EXPECT_TRUE(test::same_bits(rig.r[a], loop.r[a])) << "axis " << a;
      EXPECT_TRUE(test::same_bits(rig.u[a], loop.u[a])) << "axis " << a;
      EXPECT_TRUE(test::same_bits(rig.y[a], loop.y[a])) << "axis " << a;
      EXPECT_TRUE(test::same_bits(rig.e[a], loop.e[a])) << "axis " << a;
    }
  }
}

TEST(MimoPieces, OneAxisIsTheSisoControllerAndEmulatorBitForBit) {
  const RigConfig c = paper_setup();
  MimoLoopModel m;
  m.feedback = {c.feedback};
  m.cff = CffStructure(1, {{0, 0, c.basis}});
  const std::vector<double> r = reference_signal(c);
  MimoAxisController axis(m, 0, {r});
  FeedbackFeedforwardController siso(c.feedback, c.basis, r);
  MimoPlant plant({true_plant(c)}, m.feedback, MimoNoise{c.noise.model, {c.noise.lambda}, {}},
                  c.seed);
  PlantEmulator emulator(true_plant(c), c.noise, c.feedback, c.seed);
  axis.begin_task(c.theta_init);
  siso.begin_task(c.theta_init);
  plant.begin_task(4, 1);
  emulator.begin_task(4, 1);
  double y = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double u = axis.control(), u_siso = siso.control();
    ASSERT_TRUE(test::same_bits(&u, &u_siso, 1)) << "k = " << k;
    plant.step(&u, &y);
    const double y_siso = emulator.respond(u_siso);
    ASSERT_TRUE(test::same_bits(&y, &y_siso, 1)) << "k = " << k;
    axis.measure(y);
    siso.measure(y_siso);
    ASSERT_TRUE(test::same_bits(&axis.last().e, &siso.last().e, 1)) << "k = " << k;
  }
}

TEST(MimoPieces, ARowOfThetaIsItsEntriesInOrder) {
  const test::HDrive h = test::hdrive();  // theta = [v_xx, a_xx, a_xy, a_yx, v_yy, a_yy]
  Eigen::VectorXd theta(6);
  theta << 1, 2, 3, 4, 5, 6;
  const MimoAxisController x(h.model, 0, h.reference), y(h.model, 1, h.reference);
  EXPECT_EQ(x.row_theta(theta), (Eigen::Vector3d() << 1, 2, 3).finished());
  EXPECT_EQ(y.row_theta(theta), (Eigen::Vector3d() << 4, 5, 6).finished());
  EXPECT_THROW(x.row_theta(Eigen::VectorXd::Zero(5)), LengthMismatchError);
  MimoAxisController xx = x;
  EXPECT_THROW(xx.begin_task(Eigen::VectorXd::Zero(2)), LengthMismatchError);
  EXPECT_THROW(MimoAxisController(h.model, 2, h.reference), ConfigError);
}

TEST(MimoPieces, ACouplingEntryOfCfbIsNotDecentralised) {
  test::HDrive h = test::hdrive();
  h.model.feedback[1] = paper_feedback_controller();  // Cfb_xy: x's u needs e_y(k)
  EXPECT_FALSE(MimoAxisController(h.model, 0, h.reference).decentralised());
  EXPECT_TRUE(MimoAxisController(h.model, 1, h.reference).decentralised());
}

TEST(MimoPieces, AStepAllocatesNothing) {
  const test::HDrive h = test::hdrive();
  MimoAxisController x(h.model, 0, h.reference);
  MimoPlant plant(*h.model.true_plant, h.model.feedback, h.noise, h.seed);
  const Eigen::VectorXd theta_x = x.row_theta(h.theta0);
  double u[2] = {0.0, 0.0}, y[2] = {0.0, 0.0};
  rig::begin_counting_allocations();
  x.begin_task(theta_x);
  plant.begin_task(1, 0);
  for (int k = 0; k < 100; ++k) {
    u[0] = x.control();
    plant.step(u, y);
    x.measure(y[0]);
  }
  EXPECT_EQ(rig::end_counting_allocations(), 0);
}

}  // namespace
}  // namespace ffrig
