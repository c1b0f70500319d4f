#include "ffrig/ilc.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "ffrig/errors.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/superposed_loop.hpp"
#include "test_helpers.hpp"

namespace ffrig {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// The paper's plant and Cfb on a short task (N = 400, 0.2 s): one move of 5 mm, done by 0.1 s,
// so that dense N x N matrices and their eigendecompositions stay cheap. Noise-free.
RigConfig short_task() {
  RigConfig c = paper_setup();
  c.samples = 400;
  c.reference.start_time = 0.01;
  c.reference.moves = {0.005};
  c.noise.model = NoiseModel::kNone;
  return c;
}

Eigen::VectorXd as_vector(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// e(theta) of the short task by the rig's loop objects (superposition of their runs): the
// "true plant" the ILC baselines learn on, independent of the lifted model.
struct LoopErrors {
  explicit LoopErrors(const RigConfig& c) : loop(c) { loop.unforced_error(0, 0, unforced); }
  Eigen::VectorXd at(const Eigen::VectorXd& theta) {
    TaskData d;
    loop.fill_task(theta, 0, unforced, d);
    return as_vector(d.e);
  }
  SuperposedLoop loop;
  std::vector<double> unforced;
};

std::vector<double> sp_impulse(const RigConfig& c, double mass_factor = 1.0) {
  const TransferFunction p = true_plant(c);
  // Every mass mass_factor times the true one: P / mass_factor.
  const TransferFunction model(p.num() * (1.0 / mass_factor), p.den());
  return impulse_response(process_sensitivity(model, c.feedback), c.samples);
}

TEST(Ilc, LiftedMatrixIsTheSystemAndGramIsJTransposeJ) {
  const std::vector<double> h = test::noise(60, 3);
  const Eigen::MatrixXd j = lifted_matrix(h);
  const std::vector<double> x = test::noise(60, 4);
  const Eigen::VectorXd y = j * as_vector(x);
  const std::vector<double> ref = test::convolve(h, x, 60);  // independent convolution
  for (std::size_t k = 0; k < 60; ++k) EXPECT_NEAR(y[static_cast<Eigen::Index>(k)], ref[k], 1e-12);
  EXPECT_TRUE(j.isLowerTriangular());
  const Eigen::MatrixXd g = lifted_gram(h);
  EXPECT_LT((g - j.transpose() * j).cwiseAbs().maxCoeff(), 1e-12 * (j.transpose() * j).norm());
}

TEST(Ilc, LiftedProcessSensitivityMatchesTheLoopObjects) {
  // J Phi theta from the transfer functions equals what a unit of feedforward takes off e in
  // the rig's own loop objects (exact integrators): e(0) - e(theta0). This agreement is the
  // tolerance of the basis-function tests below.
  const RigConfig c = short_task();
  LoopErrors loop(c);
  const Eigen::MatrixXd phi = basis_regressor(c.basis, reference_signal(c));
  const Eigen::VectorXd lifted = lifted_matrix(sp_impulse(c)) * phi * c.theta0;
  const Eigen::VectorXd from_loop = as_vector(loop.unforced) - loop.at(c.theta0);
  EXPECT_LT((lifted - from_loop).norm(), 1e-8 * from_loop.norm());
  // theta0 is in the model set: e(theta0) is the loop's rounding only.
  EXPECT_LT(loop.at(c.theta0).norm(), 1e-10 * from_loop.norm());
}

TEST(Ilc, NormOptimalWithoutWeightsInvertsTheModelInOneTask) {
  // wf = wdf = 0: L = J^-1, Q = I, so e^1 = (I - J J^-1) e^0 = 0 up to the rounding of a solve
  // conditioned by J: ||e^1|| <= cond(J) N eps ||e^0||; Q = (J'J)^-1 J'J to cond(J'J) eps.
  const RigConfig c = short_task();
  const std::vector<double> h = sp_impulse(c);
  const Eigen::MatrixXd j = lifted_matrix(h);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(j.transpose() * j);
  const double cond = std::sqrt(eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff());
  LoopErrors loop(c);
  const Eigen::VectorXd e0 = as_vector(loop.unforced);
  NormOptimalIlc ilc(h, {0.0, 0.0});
  const Eigen::MatrixXd f1 = ilc.next(Eigen::MatrixXd::Zero(c.samples, 1), e0);
  const Eigen::VectorXd e1 = e0 - j * f1.col(0);
  EXPECT_LT(e1.norm(), cond * static_cast<double>(c.samples) * kEps * e0.norm());
  EXPECT_LT((ilc.robustness_matrix() - Eigen::MatrixXd::Identity(c.samples, c.samples))
                .cwiseAbs()
                .maxCoeff(),
            cond * cond * kEps);
}

TEST(Ilc, NormOptimalTrueModelConvergesToZeroErrorAsTheSpectrumPredicts) {
  // We = I, Wf = 0, WdF = d I: e^{j+1} = (I - J L) e^j = U diag(d / (s_i^2 + d)) U' e^j, with
  // U, s_i^2 the eigenvectors and eigenvalues of J J'. Every factor is < 1, so e^j -> 0; the
  // iteration (Cholesky of J'J + d I) must follow this independent prediction.
  const RigConfig c = short_task();
  const std::vector<double> h = sp_impulse(c);
  const Eigen::MatrixXd j = lifted_matrix(h);
  const NormOptimalWeights w{0.0, 1e-3};
  NormOptimalIlc ilc(h, w);
  const double d = w.wdf * ilc.scale();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(j * j.transpose());
  const Eigen::ArrayXd factor = d / (eig.eigenvalues().array().max(0.0) + d);
  ASSERT_LT(factor.maxCoeff(), 1.0);
  LoopErrors loop(c);
  const Eigen::VectorXd e0 = as_vector(loop.unforced);
  Eigen::ArrayXd coordinates = (eig.eigenvectors().transpose() * e0).array();
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(c.samples, 1);
  Eigen::VectorXd e = e0;
  for (int task = 1; task <= 10; ++task) {
    f = ilc.next(f, e);
    e = e0 - j * f.col(0);
    coordinates *= factor;
    const double predicted = coordinates.matrix().norm();
    EXPECT_NEAR(e.norm(), predicted, 1e-6 * predicted + 1e-12 * e0.norm()) << "task " << task;
  }
  // After 10 tasks the learned error is below the noise of a single task of the paper's setup
  // (lambda sqrt(N)): noise-free, the true model drives e to ~0.
  EXPECT_LT(e.norm(), paper_setup().noise.lambda * std::sqrt(static_cast<double>(c.samples)));
  EXPECT_LT(e.norm(), 1e-4 * e0.norm());
}

TEST(Ilc, NormOptimalWithRobustnessWeightConvergesToTheRidgeSolution) {
  // Wf > 0: the fixed point of f = Q (f + L (e0 - J f)) is f = (J'J + Wf)^-1 J' e0, and the
  // iteration contracts by at most wdf / (wf + wdf) = 1/2 per task here.
  const RigConfig c = short_task();
  const std::vector<double> h = sp_impulse(c);
  const Eigen::MatrixXd j = lifted_matrix(h);
  const NormOptimalWeights w{1e-4, 1e-4};
  NormOptimalIlc ilc(h, w);
  LoopErrors loop(c);
  const Eigen::VectorXd e0 = as_vector(loop.unforced);
  Eigen::MatrixXd a = j.transpose() * j;
  a.diagonal().array() += w.wf * ilc.scale();
  const Eigen::VectorXd ridge = a.ldlt().solve(j.transpose() * e0);
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(c.samples, 1);
  for (int task = 0; task < 60; ++task) f = ilc.next(f, e0 - j * f.col(0));
  EXPECT_LT((f.col(0) - ridge).norm(), 1e-9 * ridge.norm());
  // Q != I now, and Q and L are the documented matrices.
  Eigen::MatrixXd g = j.transpose() * j;
  g.diagonal().array() += (w.wf + w.wdf) * ilc.scale();
  EXPECT_LT((g * ilc.learning_matrix() - j.transpose()).norm(), 1e-8 * j.norm());
  Eigen::MatrixXd qn = j.transpose() * j;
  qn.diagonal().array() += w.wdf * ilc.scale();
  EXPECT_LT((g * ilc.robustness_matrix() - qn).norm(), 1e-8 * qn.norm());
}

TEST(Ilc, NormOptimalRefusesBadInput) {
  EXPECT_THROW(NormOptimalIlc({}, {}), ConfigError);
  EXPECT_THROW(NormOptimalIlc({1.0, 0.5}, {-1.0, 0.0}), ConfigError);
  EXPECT_THROW(NormOptimalIlc({0.0, 0.0}, {}), ConfigError);
  NormOptimalIlc ilc({1.0, 0.5}, {});
  EXPECT_THROW(ilc.next(Eigen::MatrixXd::Zero(3, 1), Eigen::MatrixXd::Zero(3, 1)),
               LengthMismatchError);
}

TEST(Ilc, BasisFunctionTrueModelGivesTheta0InOneUpdate) {
  // e(theta) = J Phi (theta0 - theta): with the true model K J Phi = I, so theta^1 = theta0
  // whatever theta^0, up to the model's mismatch with the loop. With X = J Phi D (D scaling
  // J Phi's columns to unit norm) and a mismatch ||Delta|| <= delta ||J Phi (theta0 - theta)||,
  // delta = 1e-8 (test above): ||D^-1 (theta^1 - theta0)|| <= delta cond(X) ||D^-1 (theta0 -
  // theta)||.
  const RigConfig c = short_task();
  const std::vector<double> h = sp_impulse(c);
  const Eigen::MatrixXd phi = basis_regressor(c.basis, reference_signal(c));
  const Eigen::MatrixXd jphi = lifted_matrix(h) * phi;
  const Eigen::VectorXd d = jphi.colwise().norm().cwiseInverse().transpose();
  const Eigen::MatrixXd x = jphi * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(x.transpose() * x);
  const double cond = std::sqrt(eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff());
  BasisFunctionIlc ilc(h, phi);
  LoopErrors loop(c);
  for (const Eigen::VectorXd& start :
       {Eigen::VectorXd(c.theta_init), Eigen::VectorXd(Eigen::VectorXd::Zero(2))}) {
    const double bound = 1e-8 * cond * (c.theta0 - start).cwiseQuotient(d).norm();
    const Eigen::VectorXd theta1 = ilc.next(start, loop.at(start));
    EXPECT_LT((theta1 - c.theta0).cwiseQuotient(d).norm(), bound);
    EXPECT_LT(test::max_relative_error(theta1, c.theta0), 1e-6);
    // theta0 is a fixed point: the next update moves it by less than the same bound.
    const Eigen::VectorXd theta2 = ilc.next(theta1, loop.at(theta1));
    EXPECT_LT((theta2 - c.theta0).cwiseQuotient(d).norm(), bound);
  }
}

TEST(Ilc, BasisFunctionScaledModelConvergesGeometricallyByOneMinusC) {
  // A model J / c: K = c (Phi'J'J Phi)^-1 Phi'J', so theta^{j+1} - theta0 = (1 - c) (theta^j -
  // theta0): c = 1.25 converges by -0.25 per update, c = 2.5 diverges by -1.5.
  const RigConfig c = short_task();
  const std::vector<double> h = sp_impulse(c);
  const Eigen::MatrixXd phi = basis_regressor(c.basis, reference_signal(c));
  LoopErrors loop(c);
  for (double gain : {1.25, 2.5}) {
    std::vector<double> model = h;
    for (double& v : model) v /= gain;
    BasisFunctionIlc ilc(model, phi);
    Eigen::VectorXd theta = c.theta_init;
    Eigen::VectorXd predicted = c.theta_init - c.theta0;
    for (int update = 1; update <= 5; ++update) {
      theta = ilc.next(theta, loop.at(theta));
      predicted *= 1.0 - gain;
      const Eigen::VectorXd err = theta - c.theta0;
      for (Eigen::Index i = 0; i < 2; ++i)
        EXPECT_NEAR(err[i], predicted[i],
                    1e-7 * std::abs(c.theta0[i]) + 1e-6 * std::abs(predicted[i]))
            << "c " << gain << " update " << update << " i " << i;
    }
  }
}

TEST(Ilc, BasisFunctionWithMassOffBy20PercentConvergesToTheta0Slower) {
  // A model whose masses are 1.2 (0.8) times the true ones, P_model = P / 1.2 through the same
  // feedback: theta^{j+1} - theta0 = M (theta^j - theta0) with M = I - K_model J_true Phi, so the
  // fixed point is still theta0 and the rate is M's spectral radius. S P_model is close to
  // S P / 1.2 where the reference has its energy (S P ~ 1/Cfb below the bandwidth is not
  // scaled, P above it is), so the radius is near |1 - c| = 0.2, not 0: several updates instead
  // of one.
  const RigConfig c = short_task();
  const std::vector<double> h = sp_impulse(c);
  const Eigen::MatrixXd j = lifted_matrix(h);
  const Eigen::MatrixXd phi = basis_regressor(c.basis, reference_signal(c));
  LoopErrors loop(c);
  for (double mass : {1.2, 0.8}) {
    BasisFunctionIlc ilc(sp_impulse(c, mass), phi);
    const Eigen::MatrixXd m = Eigen::MatrixXd::Identity(2, 2) - ilc.gain() * j * phi;
    const double radius = m.eigenvalues().cwiseAbs().maxCoeff();
    EXPECT_GT(radius, 0.1) << mass;
    EXPECT_LT(radius, 0.4) << mass;
    Eigen::VectorXd theta = c.theta_init;
    Eigen::VectorXd predicted = c.theta_init - c.theta0;
    for (int update = 1; update <= 20; ++update) {
      theta = ilc.next(theta, loop.at(theta));
      predicted = m * predicted;
      for (Eigen::Index i = 0; i < 2; ++i)
        EXPECT_NEAR(theta[i] - c.theta0[i], predicted[i], 1e-7 * std::abs(c.theta0[i]))
            << "mass " << mass << " update " << update;
      if (update == 1) {
        EXPECT_GT(test::max_relative_error(theta, c.theta0), 1e-3);
      }
    }
    EXPECT_LT(test::max_relative_error(theta, c.theta0), 1e-6);
  }
}

TEST(Ilc, BasisFunctionRefusesBadInput) {
  const RigConfig c = short_task();
  const Eigen::MatrixXd phi = basis_regressor(c.basis, reference_signal(c));
  EXPECT_THROW(BasisFunctionIlc(std::vector<double>(10, 1.0), phi), LengthMismatchError);
  Eigen::MatrixXd twice(phi.rows(), 2);
  twice << phi.col(0), phi.col(0);
  EXPECT_THROW(BasisFunctionIlc(sp_impulse(c), twice), ConfigError);
  BasisFunctionIlc ilc(sp_impulse(c), phi);
  EXPECT_THROW(ilc.next(c.theta0, Eigen::VectorXd::Zero(3)), LengthMismatchError);
}

}  // namespace
}  // namespace ffrig
