// A two-axis coupled two-mass stage for the rational multi-axis tests: axis x a motor of 12 kg
// coupled to an 8 kg load (anti-resonance 70 Hz, damping ratio 0.03), driven and measured at
// the motor, so that its Cff entry is B/A (numerator a, j, s; denominator d1, d2); axis y a
// rigid 14 kg carriage with viscous friction 25 N s/m ({v, a}); the y carriage's acceleration
// pushes on x with 1.5 kg (Cff_xy {a}) and x's on y with 0.8 kg (Cff_yx {a}). The paper's Ts,
// Cfb on both axes, noise S H = I (lambda 2.5e-8 m on x, 4e-8 m on y). The stage is
// Cff(theta0)^-1 (exact_stage_extended), so theta0 is exactly in the model set.
// theta = [a, j, s, d1, d2 of x <- x, a[x,y], a[y,x], v[y,y], a[y,y]].
#pragma once

#include <cmath>

#include "mimo_setup.hpp"

namespace ffrig::test {

struct RationalStage : HDrive {
  ExtendedStage extended;  // the exact stage for MimoLoop
};

/// theta0 of a two-mass entry in the basis' coordinates: the physical numbers over c0
/// (docs/rational.md, "theta0 of a stage").
inline Eigen::VectorXd two_mass_entry(double mm, double ml, double f_ar, double zeta, double Ts) {
  const double w = 2.0 * M_PI * f_ar, k = ml * w * w, c = 2.0 * zeta * std::sqrt(k * ml);
  const double M = mm + ml, a1 = c / k, a2 = ml / k;
  const double c0 = 1.0 + a1 / Ts + a2 / (Ts * Ts);
  Eigen::VectorXd theta(5);
  theta << M / c0, M * c / k / c0, mm * ml / k / c0, a1 / c0, a2 / c0;
  return theta;
}

/// `coupling_x`: with the entry x <- y (x's row then holds a rational entry beside another).
inline RationalStage rational_stage(bool coupling_x = true) {
  RationalStage s;
  const double Ts = s.Ts;
  const Basis two_mass(
      {difference_basis("a", 2, Ts), difference_basis("j", 3, Ts), difference_basis("s", 4, Ts)},
      {denominator_difference("d1", 1, Ts), denominator_difference("d2", 2, Ts)});
  const Basis a({difference_basis("a", 2, Ts)});
  const Basis va({difference_basis("v", 1, Ts), difference_basis("a", 2, Ts)});
  std::vector<CffEntry> entries = {{0, 0, two_mass}};
  if (coupling_x) entries.push_back({0, 1, a});
  entries.push_back({1, 0, a});
  entries.push_back({1, 1, va});
  s.model.cff = CffStructure(2, entries);
  s.model.feedback = diagonal_matrix({paper_feedback_controller(), paper_feedback_controller()});
  s.model.axis_names = {"x", "y"};
  const Eigen::VectorXd x = two_mass_entry(12.0, 8.0, 70.0, 0.03, Ts);
  s.theta0.resize(coupling_x ? 9 : 8);
  s.theta_init = Eigen::VectorXd::Zero(s.theta0.size());
  s.theta0.head(5) = x;
  s.theta_init[0] = 20.0;  // the rigid body, A = 1
  Eigen::Index i = 5;
  if (coupling_x) s.theta0[i++] = 1.5;
  s.theta0[i++] = 0.8;
  s.theta0[i] = 25.0;
  s.theta0[i + 1] = 14.0;
  s.theta_init[i + 1] = 10.0;
  s.model.true_plant = exact_stage(s.model.cff, s.theta0);
  s.extended = exact_stage_extended(s.model.cff, s.theta0);
  s.reference = {hdrive_reference(0.1, {0.1, -0.1}, Ts, s.samples),
                 hdrive_reference(0.22, {-0.06, 0.06}, Ts, s.samples)};
  s.noise.model = NoiseModel::kInverseSensitivity;
  s.noise.lambda = {2.5e-8, 4e-8};
  return s;
}

/// Task `task` of `realization` with Cff(theta) on the exact stage.
inline MimoTaskData rational_task(const RationalStage& s, const Eigen::VectorXd& theta,
                                  std::int64_t task, std::uint64_t realization, bool noisy = true) {
  MimoNoise noise = s.noise;
  if (!noisy) noise.model = NoiseModel::kNone;
  MimoLoop loop(*s.model.true_plant, s.model, noise, s.reference, s.seed, s.extended);
  MimoTaskData d;
  loop.run_task(theta, task, realization, d);
  return d;
}

}  // namespace ffrig::test
