// A two-mass stage driven and measured at the motor (motor 12 kg, load 10 kg, anti-resonance
// 60 Hz, 2 % damping) with the paper's Ts, Cfb, reference and noise: the stage of issue 25,
// whose inverse Cff = B/A is exactly in the rational model set of numerator a, j, s and
// denominator d1, d2 (basis.hpp, denominator_difference).
#pragma once

#include <cmath>

#include "ffrig/rig_config.hpp"

namespace ffrig::test {

/// theta0 of the stage for the basis of two_mass_setup(): the continuous
/// Cff(s) = (M s^2 + M c/k s^3 + m_m m_l/k s^4) / (1 + c/k s + m_l/k s^2) with s = delta,
/// normalised by the constant term of its denominator.
inline Eigen::VectorXd two_mass_theta0(double Ts) {
  const double mm = 12.0, ml = 10.0, f_ar = 60.0, zeta = 0.02;
  const double w = 2.0 * M_PI * f_ar, k = ml * w * w, c = 2.0 * zeta * std::sqrt(k * ml);
  const double M = mm + ml;
  const double a1 = c / k, a2 = ml / k;
  const double c0 = 1.0 + a1 / Ts + a2 / (Ts * Ts);
  Eigen::VectorXd theta(5);
  theta << M / c0, M * c / k / c0, mm * ml / k / c0, a1 / c0, a2 / c0;
  return theta;
}

/// The paper's setup with the two-mass stage's exact rational plant P = A(theta0)/B(theta0) and
/// theta_init the rigid-body feedforward (the total mass, A = 1).
inline RigConfig two_mass_setup() {
  RigConfig c = paper_setup();
  c.basis = Basis({difference_basis("a", 2, c.Ts), difference_basis("j", 3, c.Ts),
                   difference_basis("s", 4, c.Ts)},
                  {denominator_difference("d1", 1, c.Ts), denominator_difference("d2", 2, c.Ts)});
  c.theta0 = two_mass_theta0(c.Ts);
  c.theta_init = Eigen::VectorXd::Zero(5);
  c.theta_init[0] = 20.0;
  c.limits = UpdateLimits{};
  return c;
}

/// two_mass_setup() without noise: the exactness tests' loop.
inline RigConfig two_mass_noise_free() {
  RigConfig c = two_mass_setup();
  c.noise.model = NoiseModel::kNone;
  return c;
}

/// The paper's five instruments, in its order.
inline const std::vector<Method>& paper_methods() {
  static const std::vector<Method> methods = {Method::kLeastSquares, Method::kMethod1,
                                              Method::kMethod2, Method::kProposed,
                                              Method::kOptimal};
  return methods;
}

}  // namespace ffrig::test
