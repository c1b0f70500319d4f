// A covariance of theta^Delta valid for whatever noise the stage has (issue 17, item 5).
//
// The update's residual is rho = L e - L phi theta^Delta. Under the model set and at the true
// update it is -h c eps with eps white: h = L (Cfb + Cff(theta0)) / (Cfb + Cff(theta^j)) is
// known from the update (estimator.hpp), c = S H is the noise colour, 1 for the paper's noise
// model and unknown otherwise (white v: c = S, which the tuner cannot know without the plant).
//
// The colour is estimated from the data: the model set's output error eps_hat
// (residual_diagnostics.hpp) is -c eps at theta^{j+1} = theta0, whatever h is. Two steps:
//   1. Is it coloured? An AR model A(q) eps_hat = eta, its order chosen by BIC among
//      0 .. max_order (Yule-Walker, Levinson-Durbin: 1/A always stable). BIC is consistent: for
//      white eps_hat (the paper's S H = 1) it picks order 0 with probability -> 1 (measured:
//      0.3 % of the paper study's updates), and at order 0 the covariance is the S H = 1
//      sandwich bit for bit.
//   2. If so, the covariance is the sandwich with eps's autocovariance in place of lambda^2 delta:
//        cov = K [sum_{|l| <= M} k(l) gamma(l) sum_s w(s) w(s + l)^T] K^T
//      with w the h-adjoint-filtered instrument (estimator.hpp), gamma the autocovariance of
//      eps_hat and k the Parzen lag window of width M (a residual-spectrum, HAC covariance:
//      Parzen's spectral window is >= 0, so the estimate is positive semidefinite). Not the AR
//      model's spectrum: white v gives c = S, whose double zero at z = 1 (the plant's double
//      integrator) no finite AR model has, and the acceleration instrument lives exactly there.
//      Nor does the lag window: it leaks the spectrum into those zeros (intervals 1.2-2.6x too
//      wide on the own stage, converged). So with white or coloured v stated the estimator
//      takes c = S H from the model set instead (estimator.hpp), and step 2 serves only the
//      S H = 1 model with noise_max_order > 0. The model-set tests do not use this fit: they
//      whiten by the stated colour, which is known (residual_whitening.hpp).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace ffrig {

/// A(q) eps_hat = eta: the AR noise model of the model set's output error, and its
/// autocovariance for the covariance when it is coloured.
struct NoiseColour {
  std::vector<double> a{1.0};      ///< a[0] = 1, a[1..p]: A(q) = sum_k a[k] q^-k
  double innovation_variance = 0;  ///< of eta (Yule-Walker's prediction error variance)
  double residual_variance = 0;    ///< of eps_hat (lag-0 autocovariance)
  /// gamma(0 .. M) of eps_hat, M = the lag window's width; empty at order 0.
  std::vector<double> autocovariance;
  int order() const { return static_cast<int>(a.size()) - 1; }
};

/// Parzen lag window k(l / M): 1 - 6 u^2 + 6 u^3 for u <= 1/2, 2 (1 - u)^3 up to 1, then 0.
double parzen_window(double u);

/// Biased sample autocovariance gamma(0 .. max_lag) of x (mean not removed: the residual has
/// mean 0 under the model set, and a mean is a model error the diagnostics should see).
std::vector<double> autocovariance(const double* x, std::size_t n, int max_lag);

/// Yule-Walker AR fit of orders 0 .. max_order by Levinson-Durbin, the order by BIC
/// (N log sigma_p^2 + p log N). max_order >= 0; a zero or tiny signal gives order 0. At an order
/// > 0 also gamma(0 .. window - 1) for coloured_sandwich.
NoiseColour fit_noise_colour(const double* x, std::size_t n, int max_order, int window = 0);

/// x <- A(q) x (FIR, from rest), in place.
void apply_ar(const NoiseColour& c, std::vector<double>& x);
/// x <- (1 / A(q)) x (from rest), in place.
void apply_inverse_ar(const NoiseColour& c, double* x, std::size_t n);

/// Step 2 above: K [sum_l k(l) gamma(l) sum_s w(s) w(s + l)^T] K^T from gain K (n_theta x
/// n_z), `reversed_filtered` (N x n_z: w in reversed time, as sandwich_covariance takes it) and
/// c.autocovariance. @throws LengthMismatchError for sizes that do not match.
Eigen::MatrixXd coloured_sandwich(const NoiseColour& c, const Eigen::MatrixXd& gain,
                                  const Eigen::MatrixXd& reversed_filtered);

}  // namespace ffrig
