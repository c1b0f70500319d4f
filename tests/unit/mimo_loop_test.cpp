// The multi-axis closed loop (mimo_loop.hpp): its one-axis case against the SISO loop bit for
// bit, perfect feedforward of the coupled stage, no heap call in a task, bad sizes refused.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_loop.hpp"
#include "mimo_rational_setup.hpp"
#include "mimo_setup.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

TEST(MimoLoop, OneAxisIsTheSisoLoopBitForBit) {
  const RigConfig c = paper_setup();
  MimoLoopModel m;
  m.feedback = {c.feedback};
  m.cff = CffStructure(1, {{0, 0, c.basis}});
  for (NoiseModel model : {NoiseModel::kInverseSensitivity, NoiseModel::kWhite}) {
    RigConfig cc = c;
    cc.noise.model = model;
    MimoLoop loop({true_plant(cc)}, m, MimoNoise{model, {cc.noise.lambda}, {}},
                  {reference_signal(cc)}, cc.seed);
    for (std::uint64_t realization : {0u, 3u, 11u}) {
      const TaskData siso = test::paper_task(cc, cc.theta_init, 2, realization);
      MimoTaskData mimo;
      loop.run_task(cc.theta_init, 2, realization, mimo);
      ASSERT_EQ(mimo.samples(), siso.samples());
      EXPECT_TRUE(test::same_bits(mimo.y[0].data(), siso.y.data(), siso.samples()));
      EXPECT_TRUE(test::same_bits(mimo.u[0].data(), siso.u.data(), siso.samples()));
      EXPECT_TRUE(test::same_bits(mimo.e[0].data(), siso.e.data(), siso.samples()));
    }
  }
}

TEST(MimoLoop, PerfectFeedforwardOfTheCoupledStageLeavesNoError) {
  // Cff(theta0) P = I: the feedforward alone puts y on r, whatever Cfb does, coupling included;
  // with the coupling entries at 0 the cross-talk shows in e.
  const test::HDrive h = test::hdrive();
  const MimoTaskData at0 = test::hdrive_task(h, h.theta0, 0, 0, false);
  Eigen::VectorXd no_coupling = h.theta0;
  no_coupling[2] = no_coupling[3] = 0.0;
  const MimoTaskData cross = test::hdrive_task(h, no_coupling, 0, 0, false);
  for (std::size_t c = 0; c < 2; ++c) {
    double e_max = 0.0, r_max = 0.0, cross_max = 0.0;
    for (std::size_t k = 0; k < h.samples; ++k) {
      e_max = std::max(e_max, std::abs(at0.e[c][k]));
      r_max = std::max(r_max, std::abs(at0.r[c][k]));
      cross_max = std::max(cross_max, std::abs(cross.e[c][k]));
    }
    EXPECT_LT(e_max, 1e-10 * r_max) << "axis " << c;
    EXPECT_GT(cross_max, 1e-7) << "axis " << c;
  }
}

TEST(MimoLoop, ATaskAllocatesNothingOnceSetUp) {
  // The second task into the same buffers: begin_task sets coefficients in place and no sample
  // touches the heap (controller/alloc_counter.cpp counts every heap call of this thread).
  const test::HDrive h = test::hdrive();
  MimoLoop loop(*h.model.true_plant, h.model, h.noise, h.reference, 1);
  MimoTaskData d;
  loop.run_task(h.theta_init, 0, 0, d);
  rig::begin_counting_allocations();
  loop.run_task(h.theta0, 1, 0, d);
  EXPECT_EQ(rig::end_counting_allocations(), 0);
}

TEST(MimoLoop, RationalEntriesRunAsFiltersWithStateAndNoHeapCall) {
  // Each rational entry B/A is a filter whose state runs through the task: at theta0 the
  // feedforward alone puts y on r (the exact stage in long double), and a second task allocates
  // nothing.
  const test::RationalStage s = test::rational_stage();
  MimoLoop loop(*s.model.true_plant, s.model, MimoNoise{NoiseModel::kNone, {0.0, 0.0}, {}},
                s.reference, 1, s.extended);
  MimoTaskData d;
  loop.run_task(s.theta_init, 0, 0, d);
  rig::begin_counting_allocations();
  loop.run_task(s.theta0, 1, 0, d);
  EXPECT_EQ(rig::end_counting_allocations(), 0);
  for (std::size_t c = 0; c < 2; ++c) {
    double e_max = 0.0, r_max = 0.0;
    for (std::size_t k = 0; k < s.samples; ++k) {
      e_max = std::max(e_max, std::abs(d.e[c][k]));
      r_max = std::max(r_max, std::abs(d.r[c][k]));
    }
    EXPECT_LT(e_max, 1e-10 * r_max) << "axis " << c;
  }
  // An unstable A(theta) is never applied: the task refuses to start, naming the entry.
  Eigen::VectorXd bad = s.theta0;
  bad[4] = -bad[4];
  try {
    loop.run_task(bad, 2, 0, d);
    ADD_FAILURE() << "an unstable A(theta) ran";
  } catch (const UnstableFilterError& e) {
    EXPECT_NE(std::string(e.what()).find("Cff entry (0, 0)"), std::string::npos) << e.what();
  }
}

TEST(MimoLoop, RefusesMismatchedSizes) {
  const test::HDrive h = test::hdrive();
  EXPECT_THROW(MimoLoop(*h.model.true_plant, h.model, MimoNoise{NoiseModel::kNone, {0.0}, {}},
                        h.reference, 1),
               ConfigError);
  MimoLoop loop(*h.model.true_plant, h.model, h.noise, h.reference, 1);
  MimoTaskData d;
  EXPECT_THROW(loop.run_task(Eigen::VectorXd::Zero(3), 0, 0, d), LengthMismatchError);
}

}  // namespace
}  // namespace ffrig
