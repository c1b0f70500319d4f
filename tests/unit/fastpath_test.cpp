// The fast path (fastpath/, batched lanes and SIMD kernels) against core's reference estimator,
// on every instrument of the table; and a sixth instrument added by one table row and one
// function (InstrumentRegistration: the row as it would stand in core/src/instrument_table.cpp).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstring>
#include <string>

#include "ffrig/batched_estimator.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/instrument_table.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/theory.hpp"
#include "same_update.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

using test::paper_task;

using test::expect_same_update;
using test::same_bits;

// Estimator settings the fast path has separate code for: the plain instrument, and the general
// criterion (prefilter L, lagged instruments, a weighting W).
std::vector<std::pair<std::string, EstimatorConfig>> settings(const RigConfig& c) {
  EstimatorConfig general = c.estimator;
  general.prefilter = TransferFunction(Polynomial({0.5}), Polynomial({1.0, -0.5}));
  general.instrument_lags = 1;
  general.weighting = Eigen::MatrixXd::Identity(4, 4);
  general.weighting(0, 0) = 3.0;
  return {{"plain", c.estimator}, {"general", general}};
}

// The fast path (a batch of three lanes, and each request alone) against the reference on one
// instrument of the table, with both settings. The summation order is the same in both
// (interleaved_sum; the SIMD filters give the scalar kernels' bits lane by lane;
// -ffp-contract=off), so the agreement is bit for bit: no tolerance. samples: N (0: the
// paper's).
void expect_fast_path_equals_reference(Method method, std::size_t samples = 0) {
  RigConfig c = paper_setup();  // noisy: the instruments differ
  if (samples > 0) c.samples = samples;
  const LoopModel model = loop_model(c);
  const Instrument& ins = instrument(method);
  const Eigen::VectorXd theta = c.theta_init;
  std::vector<TaskData> first, second;
  for (std::uint64_t l = 0; l < 3; ++l) {
    first.push_back(paper_task(c, theta, 0, l));
    second.push_back(paper_task(c, theta, 1, l));
  }
  for (const auto& [label, base] : settings(c)) {
    EstimatorConfig est = base;
    est.method = method;
    const bool two = ins.tasks == 2;
    std::vector<UpdateRequest> requests;
    for (std::size_t l = 0; l < first.size(); ++l)
      requests.push_back({&first[l], two ? &second[l] : nullptr});
    std::vector<UpdateAttempt> lanes(requests.size());
    EstimatorCache cache;
    estimate_updates(model, est, requests.data(), requests.size(), cache, lanes.data());
    for (std::size_t l = 0; l < requests.size(); ++l) {
      const std::string what = std::string(ins.name) + ", " + label + ", lane " + std::to_string(l);
      const Update ref = estimate_update(model, est, first[l], two ? &second[l] : nullptr);
      EXPECT_EQ(ref.method, method) << what;
      ASSERT_TRUE(lanes[l].update.has_value()) << what;
      expect_same_update(*lanes[l].update, ref, what);
      // One request alone through the fast path, with the cache of the batch.
      expect_same_update(
          estimate_update_fast(model, est, first[l], two ? &second[l] : nullptr, cache), ref,
          what + " (alone)");
    }
  }
}

TEST(FastPath, EqualsTheReferenceOnEveryInstrumentOfTheTable) {
  ASSERT_GE(instrument_table().size(), 5u);
  for (const Method method : all_methods()) expect_fast_path_equals_reference(method);
}

// N (2003, past the reference's 0.92 s) not a multiple of the sums' blocks of 16 samples nor of
// their chunks of 256 (dots), nor of the SIMD lanes' 8: every kernel's tail.
TEST(FastPath, EqualsTheReferenceWithTailsInEveryKernel) {
  for (const Method method : all_methods()) expect_fast_path_equals_reference(method, 2003);
}

// A caller that has seen the data finite and shares one reference among the requests
// (UpdateRequest::finite, ::shared_r; the superposed loop's sessions) gets the same bits, also
// with the reference known by its loop's id (::shared_r_id): then the cache finds its entry by
// the id call after call.
TEST(FastPath, SeenFiniteDataAndASharedReferenceGiveTheSameUpdates) {
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  std::vector<TaskData> first, second;
  for (std::uint64_t l = 0; l < 3; ++l) {
    first.push_back(paper_task(c, c.theta_init, 0, l));
    second.push_back(paper_task(c, c.theta_init, 1, l));
  }
  const std::vector<double> shared = first[0].r;
  for (const Method method : all_methods()) {
    EstimatorConfig est = c.estimator;
    est.method = method;
    const bool two = instrument(method).tasks == 2;
    EstimatorCache cache;
    // Without an id, then by the id twice (the second call finds the entry the first made).
    for (const std::uint64_t id : {0u, 7u, 7u}) {
      std::vector<UpdateRequest> requests;
      for (std::size_t l = 0; l < first.size(); ++l)
        requests.push_back({&first[l], two ? &second[l] : nullptr, true, &shared, id});
      std::vector<UpdateAttempt> lanes(requests.size());
      estimate_updates(model, est, requests.data(), requests.size(), cache, lanes.data());
      for (std::size_t l = 0; l < requests.size(); ++l) {
        const std::string what = std::string(method_name(method)) + ", lane " + std::to_string(l) +
                                 ", id " + std::to_string(id);
        ASSERT_TRUE(lanes[l].update.has_value()) << what;
        expect_same_update(*lanes[l].update,
                           estimate_update(model, est, first[l], two ? &second[l] : nullptr), what);
      }
    }
  }
}

// m2's two references are compared unless the caller vouches for them (shared_r_id): the id
// really stands in for the comparison, and without it a different r is refused.
TEST(FastPath, TheLoopIdStandsInForComparingM2sTwoReferences) {
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  EstimatorConfig est = c.estimator;
  est.method = Method::kMethod2;
  const TaskData a = paper_task(c, c.theta_init, 0, 0);
  TaskData b = paper_task(c, c.theta_init, 1, 0);
  b.r[5] += 1e-9;  // a reference the id says is a's: the caller's promise, not checked
  const std::vector<double> shared = a.r;
  EstimatorCache cache;
  UpdateAttempt vouched, compared;
  const UpdateRequest with_id{&a, &b, true, &shared, 7};
  estimate_updates(model, est, &with_id, 1, cache, &vouched);
  EXPECT_TRUE(vouched.update.has_value());
  const UpdateRequest without_id{&a, &b, true, &shared};
  estimate_updates(model, est, &without_id, 1, cache, &compared);
  ASSERT_TRUE(compared.error);
  try {
    std::rethrow_exception(compared.error);
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("different references"), std::string::npos) << e.what();
  }
}

TEST(FastPath, RefusesWhatTheReferenceRefusesWithTheSameError) {
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  TaskData bad = paper_task(c, c.theta_init, 0, 0);
  bad.y[17] = NAN;
  for (const Method method : all_methods()) {
    const Instrument& ins = instrument(method);
    EstimatorConfig est = c.estimator;
    est.method = method;
    const TaskData* second = ins.tasks == 2 ? &bad : nullptr;
    std::string ref, fast;
    try {
      estimate_update(model, est, bad, second);
    } catch (const NonFiniteDataError& e) {
      ref = e.what();
    }
    EstimatorCache cache;
    try {
      estimate_update_fast(model, est, bad, second, cache);
    } catch (const NonFiniteDataError& e) {
      fast = e.what();
    }
    EXPECT_NE(ref.find("sample 17"), std::string::npos) << ins.name << ": " << ref;
    EXPECT_EQ(fast, ref) << ins.name;
  }
}

// --- A sixth instrument: one table row and one function, nothing else ---

// z = Psi r delayed by D samples (zero before the start); with no noise in it, it is its own
// noise-free limit for the theory.
template <int D>
Eigen::MatrixXd delayed(const Basis& basis, const std::vector<double>& r) {
  const Eigen::MatrixXd psi_r = basis_applied(basis, r);
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(psi_r.rows(), psi_r.cols());
  z.bottomRows(psi_r.rows() - D) = psi_r.topRows(psi_r.rows() - D);
  return z;
}
template <int D>
Eigen::MatrixXd delayed_reference_z(const InstrumentInputs& in) {
  return delayed<D>(in.model.basis, in.task.r);
}
template <int D>
Eigen::MatrixXd delayed_reference_theory_z(const TheoryInputs& in) {
  return delayed<D>(in.model.basis, in.r);
}

// The row, as it would stand in core/src/instrument_table.cpp's product_rows().
const Instrument kDelayedReference{"m1-delayed",
                                   "q^-3 Psi r",
                                   "Method 1 delayed by 3 samples (a test)",
                                   /*tasks=*/1,
                                   /*needs_true_plant=*/false,
                                   /*bootstrapped=*/false,
                                   delayed_reference_z<3>,
                                   {delayed_reference_theory_z<3>, false}};

TEST(ToyInstrument, EverythingThatReadsTheTableKnowsIt) {
  const std::size_t rows = instrument_table().size();
  {
    const InstrumentRegistration toy(kDelayedReference);
    EXPECT_EQ(toy.method().row(), rows);
    EXPECT_EQ(parse_method("m1-delayed"), toy.method());
    EXPECT_STREQ(method_name(toy.method()), "m1-delayed");
    EXPECT_EQ(tasks_per_update(toy.method()), 1);
    EXPECT_EQ(all_methods().back(), toy.method());  // the study's default list
    EXPECT_EQ(method_names().substr(method_names().size() - 12), ", m1-delayed");
    EXPECT_NE(method_listing().find("\nm1-delayed\t1\tno\tno\tyes\tq^-3 Psi r\tMethod 1 delayed"),
              std::string::npos)
        << method_listing();
    EXPECT_THROW(InstrumentRegistration again(kDelayedReference), ConfigError);
  }
  EXPECT_EQ(instrument_table().size(), rows);  // the registration has ended
  EXPECT_THROW(parse_method("m1-delayed"), ConfigError);
}

TEST(ToyInstrument, TheFastPathEqualsTheReferenceOnIt) {
  const InstrumentRegistration toy(kDelayedReference);
  expect_fast_path_equals_reference(toy.method());  // formed by its function, lane by lane
}

TEST(ToyInstrument, WithoutDelayIsMethod1BitForBit) {
  Instrument undelayed = kDelayedReference;
  undelayed.name = "m1-delayed-0";
  undelayed.form = delayed_reference_z<0>;
  undelayed.theory.z = delayed_reference_theory_z<0>;
  const InstrumentRegistration toy(undelayed);
  const RigConfig c = paper_setup();
  const TaskData d = paper_task(c, c.theta_init, 0, 2);
  EstimatorConfig est = c.estimator;
  est.method = Method::kMethod1;
  const Update m1 = estimate_update(loop_model(c), est, d);
  est.method = toy.method();
  Update z0 = estimate_update(loop_model(c), est, d);
  EXPECT_EQ(z0.method, toy.method());
  z0.method = Method::kMethod1;
  expect_same_update(z0, m1, "d = 0");
  // Table I from the row as well: d = 0 has m1's covariance, bit for bit.
  const TheoryPoint at{c.theta0, c.theta0, Eigen::VectorXd()};
  const auto p_z0 =
      asymptotic_covariance(toy.method(), loop_model(c), reference_signal(c), c.noise.lambda, at);
  const auto p_m1 = asymptotic_covariance(Method::kMethod1, loop_model(c), reference_signal(c),
                                          c.noise.lambda, at);
  ASSERT_TRUE(p_z0.has_value() && p_m1.has_value());
  EXPECT_TRUE(same_bits(*p_z0, *p_m1));
}

TEST(ToyInstrument, TheTheoryOfTheDelayedOneIsBoundedByTheOptimalInstrument) {
  // Any instrument uncorrelated with the noise has P_IV >= P_opt (Sect. IV; Lemma A.4 of
  // Soderstrom & Stoica): the covariance Table I forms from the toy row must obey it.
  const InstrumentRegistration toy(kDelayedReference);
  const RigConfig c = paper_setup();
  const TheoryPoint at{c.theta0, c.theta0, Eigen::VectorXd()};
  const auto p = [&](Method m) {
    return *asymptotic_covariance(m, loop_model(c), reference_signal(c), c.noise.lambda, at);
  };
  const Eigen::MatrixXd p_toy = p(toy.method()), p_opt = p(Method::kOptimal);
  const Eigen::VectorXd d = p_opt.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd diff = d.asDiagonal() * (p_toy - p_opt) * d.asDiagonal();
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(diff).eigenvalues().minCoeff(), -1e-9);
  EXPECT_FALSE(same_bits(p_toy, p(Method::kMethod1)));  // the delay changes the covariance
}

TEST(ToyInstrument, DelayedIsConsistentNoiseFreeAndDiffersFromMethod1UnderNoise) {
  // Noise-free, e = phi theta0^Delta sample by sample, so every instrument with R_N of full
  // rank solves (4) exactly: theta^{j+1} = theta0 to the regressor's floor (the bound the other
  // instruments meet in estimator_test). Under noise a different z gives a different estimate.
  const InstrumentRegistration toy(kDelayedReference);
  RigConfig c = paper_setup();
  EstimatorConfig est = c.estimator;
  est.method = toy.method();
  c.noise.model = NoiseModel::kNone;
  const Update clean = estimate_update(loop_model(c), est, paper_task(c, c.theta_init, 0, 0));
  EXPECT_LT(test::max_relative_error(clean.theta_next, c.theta0), 5e-9);
  EXPECT_EQ(clean.method, toy.method());
  EXPECT_EQ(clean.bootstrap_steps, 1);

  const RigConfig noisy = paper_setup();
  const TaskData d = paper_task(noisy, noisy.theta_init, 0, 0);
  const Update delayed = estimate_update(loop_model(noisy), est, d);
  est.method = Method::kMethod1;
  const Update m1 = estimate_update(loop_model(noisy), est, d);
  EXPECT_FALSE(same_bits(delayed.theta_next, m1.theta_next));
  // Both are consistent estimates from the same data: sd(toy - m1) <= sd(toy) + sd(m1), so
  // four times that bounds the difference (a 4-sigma event has probability < 1e-4).
  for (Eigen::Index i = 0; i < delayed.theta_next.size(); ++i)
    EXPECT_LT(std::abs(delayed.theta_next[i] - m1.theta_next[i]), 4 * (delayed.std[i] + m1.std[i]))
        << i;
}

// --- Everything else comes from the table ---

TEST(InstrumentTable, NamesValidationAndListingComeFromTheTable) {
  const auto& t = instrument_table();
  std::string names;
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(parse_method(t[i].name), Method(i));
    EXPECT_STREQ(method_name(Method(i)), t[i].name);
    EXPECT_EQ(tasks_per_update(Method(i)), t[i].tasks);
    EXPECT_EQ(&instrument(Method(i)), &t[i]);
    names += (i ? ", " : "") + std::string(t[i].name);
  }
  EXPECT_EQ(method_names(), names);
  EXPECT_EQ(all_methods().size(), t.size());
  try {
    parse_method("iv");
    ADD_FAILURE() << "parse_method accepted 'iv'";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("(valid: " + names + ")"), std::string::npos) << e.what();
  }
  const std::string listing = method_listing();
  EXPECT_EQ(static_cast<std::size_t>(std::count(listing.begin(), listing.end(), '\n')),
            t.size() + 1);
  EXPECT_EQ(listing.find("m2\t2\tno\tno\tyes\t"), listing.find("\nm2\t") + 1);
  EXPECT_NE(listing.find("\nopt\t1\tyes\tno\tyes\t"), std::string::npos);
  EXPECT_NE(listing.find("\nprop\t1\tno\tyes\tyes\t"), std::string::npos);
  EXPECT_NE(listing.find("\nls\t1\tno\tno\tno\t"), std::string::npos);
  EXPECT_THROW(instrument(Method(t.size())), ConfigError);
  // The named Methods are the rows of their names.
  EXPECT_STREQ(method_name(Method::kLeastSquares), "ls");
  EXPECT_STREQ(method_name(Method::kMethod1), "m1");
  EXPECT_STREQ(method_name(Method::kMethod2), "m2");
  EXPECT_STREQ(method_name(Method::kProposed), "prop");
  EXPECT_STREQ(method_name(Method::kOptimal), "opt");
}

TEST(InstrumentTable, TheTablesRequirementsAreEnforced) {
  const RigConfig c = paper_setup();
  const TaskData d = paper_task(c, c.theta_init, 0, 0);
  LoopModel no_plant = loop_model(c);
  no_plant.true_plant.reset();
  for (const Method method : all_methods()) {
    const Instrument& ins = instrument(method);
    EstimatorConfig est = c.estimator;
    est.method = method;
    if (ins.tasks == 2) {
      EXPECT_THROW(estimate_update(loop_model(c), est, d), ConfigError) << ins.name;
    } else if (ins.needs_true_plant) {
      EXPECT_THROW(estimate_update(no_plant, est, d), ConfigError) << ins.name;
    } else {
      EXPECT_NO_THROW(estimate_update(no_plant, est, d)) << ins.name;
    }
    if (ins.bootstrapped) {
      EXPECT_GT(estimate_update(loop_model(c), est, d).bootstrap_steps, 1);
    }
  }
}

}  // namespace
}  // namespace ffrig
