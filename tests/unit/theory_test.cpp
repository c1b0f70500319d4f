#include "ffrig/theory.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>

#include "ffrig/closed_loop.hpp"
#include "ffrig/instrument_table.hpp"
#include "ffrig/instruments.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

Eigen::MatrixXd theory(Method m, const RigConfig& c, const Eigen::VectorXd& theta) {
  return *asymptotic_covariance(m, loop_model(c), reference_signal(c), c.noise.lambda,
                                TheoryPoint{theta, theta, Eigen::VectorXd()});
}

// Smallest eigenvalue of (A - B) relative to the size of B: >= 0 means A >= B.
double min_relative_eigenvalue(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  // Compare in a scaled basis so that theta_a and theta_s count alike.
  const Eigen::VectorXd d = b.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd diff = d.asDiagonal() * (a - b) * d.asDiagonal();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(diff).eigenvalues().minCoeff();
}

TEST(Theory, OptimalIsTheLowerBound) {
  // Sect. IV: P_IV,1 > P_opt and P_IV,2 > P_opt (Lemma A.4 of Soderstrom & Stoica).
  const RigConfig c = paper_setup();
  const Eigen::MatrixXd p_opt = theory(Method::kOptimal, c, c.theta0);
  const Eigen::MatrixXd p_m1 = theory(Method::kMethod1, c, c.theta0);
  const Eigen::MatrixXd p_m2 = theory(Method::kMethod2, c, c.theta0);
  EXPECT_GT(min_relative_eigenvalue(p_m1, p_opt), -1e-9);
  EXPECT_GT(min_relative_eigenvalue(p_m2, p_opt), -1e-9);
  // ... and strictly worse in theta_s for m1 (the paper's Fig. 4).
  EXPECT_GT(p_m1(1, 1), 1.5 * p_opt(1, 1));
  EXPECT_FALSE(asymptotic_covariance(Method::kLeastSquares, loop_model(c), reference_signal(c),
                                     c.noise.lambda,
                                     TheoryPoint{c.theta0, c.theta0, Eigen::VectorXd()}));
}

TEST(Theory, ProposedAtTheta0IsOptimal) {
  // At theta0, Psi (Cfb + Cff(theta0))^-1 r = Psi S P r = phi_r: z_p = z_opt (eq. 11).
  const RigConfig c = paper_setup();
  const Eigen::MatrixXd p_opt = theory(Method::kOptimal, c, c.theta0);
  const Eigen::MatrixXd p_prop = theory(Method::kProposed, c, c.theta0);
  EXPECT_LT(((p_prop - p_opt).cwiseAbs().cwiseQuotient(p_opt.cwiseAbs())).maxCoeff(), 1e-6);
  // Away from theta0 the instrument is not optimal any more.
  EXPECT_GT(min_relative_eigenvalue(theory(Method::kProposed, c, c.theta_init), p_opt), -1e-9);
}

// A study forms Psi S P r once for all its Table I points (TheoryPoint::phi_r): the same
// covariance bit for bit as each point forming it, for every method with a theory, at theta0
// and away from it; a phi_r of another size is not used.
TEST(Theory, GivenPhiRGivesTheSameBits) {
  const RigConfig c = paper_setup();
  const LoopModel model = loop_model(c);
  const std::vector<double> r = reference_signal(c);
  const Eigen::MatrixXd phi_r = basis_filtered(model.basis, process_sensitivity(model), r);
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Zero(phi_r.rows() - 1, phi_r.cols());
  for (Method m : {Method::kMethod1, Method::kMethod2, Method::kProposed, Method::kOptimal})
    for (const Eigen::VectorXd& theta : {c.theta0, c.theta_init}) {
      TheoryPoint at{theta, theta, c.theta0};
      const Eigen::MatrixXd formed = *asymptotic_covariance(m, model, r, c.noise.lambda, at);
      at.phi_r = &phi_r;
      const Eigen::MatrixXd given = *asymptotic_covariance(m, model, r, c.noise.lambda, at);
      at.phi_r = &wrong;
      const Eigen::MatrixXd unused = *asymptotic_covariance(m, model, r, c.noise.lambda, at);
      ASSERT_EQ(given.size(), formed.size()) << method_name(m);
      EXPECT_EQ(std::memcmp(given.data(), formed.data(), sizeof(double) * formed.size()), 0)
          << method_name(m);
      EXPECT_EQ(std::memcmp(unused.data(), formed.data(), sizeof(double) * formed.size()), 0)
          << method_name(m);
    }
}

TEST(Theory, CovarianceScalesWithLambdaSquared) {
  RigConfig c = paper_setup();
  const Eigen::MatrixXd p1 = theory(Method::kMethod1, c, c.theta0);
  c.noise.lambda *= 3.0;
  const Eigen::MatrixXd p3 = theory(Method::kMethod1, c, c.theta0);
  EXPECT_LT(((p3 - 9.0 * p1).cwiseAbs().cwiseQuotient(p1.cwiseAbs())).maxCoeff(), 1e-12);
}

TEST(Theory, MonteCarloSpreadAgreesWithTableI) {
  // m realizations of an update from theta0 (where the residual is white): the spread of each
  // parameter matches sqrt(diag(P_IV / N)) within 4 sampling errors of a std, 4/sqrt(2(m-1)).
  const RigConfig c = paper_setup();
  const int m = 120;
  const double tol = 4.0 / std::sqrt(2.0 * (m - 1));
  for (Method method : {Method::kMethod1, Method::kOptimal}) {
    const Eigen::MatrixXd p = theory(method, c, c.theta0) / static_cast<double>(c.samples);
    Eigen::MatrixXd est(m, 2);
    EstimatorConfig e = c.estimator;
    e.method = method;
    for (int l = 0; l < m; ++l) {
      FeedbackFeedforwardController ctrl(c.feedback, c.basis, reference_signal(c));
      PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
      TaskData d;
      run_task(ctrl, plant, c.theta0, 0, static_cast<std::uint64_t>(l), d);
      est.row(l) = estimate_update(loop_model(c), e, d).theta_next.transpose();
    }
    const Eigen::RowVectorXd mean = est.colwise().mean();
    const Eigen::RowVectorXd sd =
        ((est.rowwise() - mean).colwise().squaredNorm() / (m - 1)).cwiseSqrt();
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(sd[i] / std::sqrt(p(i, i)), 1.0, tol) << method_name(method) << " param " << i;
  }
}

}  // namespace
}  // namespace ffrig
