// The rational basis's fast path (fastpath/src/rational_batched.cpp) against core's reference:
// every theta iterate and covariance bit for bit, realizations in one batch, for every method
// on a few seeds and estimator configs.
#include "ffrig/rational_batched.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "ffrig/errors.hpp"
#include "ffrig/rational_estimator.hpp"
#include "ffrig/rig_config.hpp"
#include "test_helpers.hpp"
#include "two_mass_setup.hpp"

namespace ffrig {
namespace {

const std::vector<Method> kPaperMethods = {Method::kLeastSquares, Method::kMethod1,
                                           Method::kMethod2, Method::kProposed, Method::kOptimal};

// `tasks` iterates of `realizations` lanes from `start`, the reference one request at a time
// and the fast path all lanes in one call, each lane's next theta from its own reference update:
// the fast path's theta_next and covariance must be the reference's bits at every iterate.
void expect_identical_iterates(const RigConfig& c, const Eigen::VectorXd& start, int realizations,
                               int tasks) {
  const LoopModel model = loop_model(c);
  for (Method m : kPaperMethods) {
    EstimatorConfig est = c.estimator;
    est.method = m;
    std::vector<Eigen::VectorXd> theta(static_cast<std::size_t>(realizations), start);
    for (int j = 0; j < tasks; ++j) {
      std::vector<TaskData> first, second;
      for (int l = 0; l < realizations; ++l) {
        const auto lane = static_cast<std::size_t>(l);
        first.push_back(test::paper_task(c, theta[lane], 2 * j, static_cast<std::uint64_t>(l)));
        second.push_back(
            test::paper_task(c, theta[lane], 2 * j + 1, static_cast<std::uint64_t>(l)));
      }
      std::vector<UpdateRequest> requests;
      for (int l = 0; l < realizations; ++l)
        requests.push_back(
            {&first[static_cast<std::size_t>(l)], &second[static_cast<std::size_t>(l)]});
      std::vector<UpdateAttempt> fast(requests.size());
      estimate_rational_updates(model, est, requests.data(), requests.size(), fast.data());
      for (int l = 0; l < realizations; ++l) {
        const auto lane = static_cast<std::size_t>(l);
        const Update ref = estimate_rational_update(model, est, first[lane], &second[lane]);
        ASSERT_TRUE(fast[lane].update.has_value()) << method_name(m) << " task " << j;
        EXPECT_EQ(fast[lane].update->theta_next, ref.theta_next)
            << method_name(m) << " lane " << l << " task " << j;
        EXPECT_EQ(fast[lane].update->covariance, ref.covariance)
            << method_name(m) << " lane " << l << " task " << j;
        EXPECT_EQ(fast[lane].update->lambda_hat, ref.lambda_hat) << method_name(m);
        EXPECT_EQ(fast[lane].update->bootstrap_steps, ref.bootstrap_steps) << method_name(m);
        theta[lane] = ref.theta_next;
      }
    }
  }
}

TEST(RationalBatched, EveryIterateIsTheReferencesBits) {
  RigConfig c = test::two_mass_setup();
  for (std::uint64_t seed : {1u, 7u}) {
    c.seed = seed;
    expect_identical_iterates(c, c.theta_init, 3, 3);
  }
}

TEST(RationalBatched, WhiteNoiseAndLaggedInstrumentsAreTheReferencesBits) {
  // Another residual filter h (white v) and n_z = 2 n_theta (one lag), on another seed, from
  // near theta0 (from the rigid body, ls's biased first step under white v is unstable).
  RigConfig c = test::two_mass_setup();
  c.seed = 3;
  c.noise.model = NoiseModel::kWhite;
  c.estimator.noise_model = NoiseModel::kWhite;
  c.estimator.instrument_lags = 1;
  expect_identical_iterates(c, c.theta0 * (1.0 + 1e-3), 2, 2);
}

TEST(RationalBatched, AFailedRequestFailsAloneAsInTheReference) {
  // Lane 1 ran with an unstable A(theta): its error is the reference's, lanes 0 and 2 are solved.
  RigConfig c = test::two_mass_setup();
  c.estimator.method = Method::kMethod1;
  const LoopModel model = loop_model(c);
  std::vector<TaskData> tasks;
  for (std::uint64_t l = 0; l < 3; ++l) tasks.push_back(test::paper_task(c, c.theta_init, 0, l));
  tasks[1].theta[4] = -c.theta0[4];
  std::vector<UpdateRequest> requests;
  for (const TaskData& t : tasks) requests.push_back({&t, nullptr});
  std::vector<UpdateAttempt> out(3);
  estimate_rational_updates(model, c.estimator, requests.data(), 3, out.data());
  ASSERT_TRUE(out[1].error);
  EXPECT_THROW(std::rethrow_exception(out[1].error), UnstableFilterError);
  for (std::size_t l : {0u, 2u}) {
    ASSERT_TRUE(out[l].update.has_value()) << l;
    EXPECT_EQ(out[l].update->theta_next,
              estimate_rational_update(model, c.estimator, tasks[l]).theta_next);
  }
}

}  // namespace
}  // namespace ffrig
