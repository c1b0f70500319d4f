// The rational basis's figure data (cff_response.hpp): at theta0 |B/A| is the stage's |P^-1| to
// rounding at every frequency, the polynomial fit recovers a stage that is a polynomial, and on
// the two-mass example it cannot follow the anti-resonance that B/A holds.
#include "ffrig/study/cff_response.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"

namespace ffrig::study {
namespace {

RigConfig example() {
  return load_rig_config(std::string(FFRIG_SOURCE_DIR) + "/examples/two_mass/stage.toml");
}

// sum_i |c_i| / |sum_i c_i z^-i|: how much the rounding of a polynomial's value at z (and of its
// coefficients, printed to 17 digits in the config) is amplified by the cancellation of its
// terms. The differences (1 - q^-1)^n / Ts^n cancel strongly at low frequency.
double cancellation(const Polynomial& p, std::complex<double> z) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += std::abs(p[i]);
  return sum / std::abs(p.at(z));
}

TEST(CffResponse, AtTheta0TheRationalCffIsTheInverseOfTheStageToRounding) {
  const RigConfig rig = example();
  const CffResponse c = cff_response(rig, {{"theta0", rig.theta0}});
  const TransferFunction plant = true_plant(rig);
  const TransferFunction cff = rig.basis.cff(rig.theta0);
  ASSERT_EQ(c.rational.size(), 1u);
  ASSERT_EQ(c.frequency.size(), 400u);
  EXPECT_DOUBLE_EQ(c.frequency.front(), 1.0);
  EXPECT_LT(c.frequency.back(), 0.5 / rig.Ts);
  const double eps = std::numeric_limits<double>::epsilon();
  for (std::size_t k = 0; k < c.frequency.size(); ++k) {
    const std::complex<double> z = std::polar(1.0, 2.0 * M_PI * c.frequency[k] * rig.Ts);
    // Each of the four polynomials is summed with a relative error <= its length times eps
    // times its cancellation factor (Higham, Accuracy and Stability, 3.1), coefficients
    // included; the magnitude's relative error is at most their sum. Factor 2: the complex
    // products' own rounding.
    const double bound = 2.0 * 5.0 * eps *
                         (cancellation(cff.num(), z) + cancellation(cff.den(), z) +
                          cancellation(plant.num(), z) + cancellation(plant.den(), z));
    EXPECT_NEAR(c.rational[0][k] / c.inverse_plant[k], 1.0, bound)
        << "at " << c.frequency[k] << " Hz";
  }
}

TEST(CffResponse, PolynomialFitRecoversAStageThatIsAPolynomial) {
  // The paper's stage: P^-1 = Psi theta0 exactly, so the noise-free fit is theta0 up to what the
  // long-double filters leave of e(theta0) = S r - S P Psi theta0 r = 0: 1.4e-8 m against
  // max |S r| = 2.8e-3 m (5e-6 of it, measured), which the weakly excited theta_s amplifies to
  // 3e-5 of its value. 1e-4: that, with a margin of 3, and 30 times below the study's own
  // spread of theta_s at m = 1 (Table I: 0.3 % of theta_s).
  const RigConfig rig = paper_setup();
  const Eigen::VectorXd theta = polynomial_fit(rig);
  ASSERT_EQ(theta.size(), rig.theta0.size());
  for (Eigen::Index i = 0; i < theta.size(); ++i)
    EXPECT_NEAR(theta[i] / rig.theta0[i], 1.0, 1e-4) << rig.basis.names()[i];
}

TEST(CffResponse, OnTheTwoMassStageThePolynomialMissesTheAntiResonanceThatBOverAHolds) {
  const RigConfig rig = example();
  const CffResponse c = cff_response(rig, {{"theta0", rig.theta0}});
  // The polynomial's acceleration coefficient carries the stage's rigid body: at low frequency
  // it follows |P^-1| as B/A does.
  EXPECT_NEAR(c.polynomial.front() / c.inverse_plant.front(), 1.0, 0.02);
  // Around the anti-resonance (120 Hz, damping 0.03: a pair of poles of P^-1) no polynomial in
  // the differences follows |P^-1|: somewhere in 60..250 Hz it is off by more than 30 % (measured
  // 0.61 at 97 Hz and 1.96 at 207 Hz), where B/A at theta0 is |P^-1| to 1e-6.
  double worst = 1.0;
  for (std::size_t k = 0; k < c.frequency.size(); ++k) {
    if (c.frequency[k] < 60.0 || c.frequency[k] > 250.0) continue;
    const double ratio = c.polynomial[k] / c.inverse_plant[k];
    if (std::abs(std::log(ratio)) > std::abs(std::log(worst))) worst = ratio;
    EXPECT_NEAR(c.rational[0][k] / c.inverse_plant[k], 1.0, 1e-6) << c.frequency[k] << " Hz";
  }
  EXPECT_GT(std::abs(std::log(worst)), std::log(1.3)) << "polynomial / |P^-1| = " << worst;
}

TEST(CffResponse, NamesWhatIsWrong) {
  const RigConfig rig = example();
  EXPECT_THROW(cff_response(paper_setup(), {}), ConfigError);  // polynomial: nothing rational
  EXPECT_THROW(cff_response(rig, {{"short", Eigen::VectorXd::Zero(3)}}), ConfigError);
}

}  // namespace
}  // namespace ffrig::study
