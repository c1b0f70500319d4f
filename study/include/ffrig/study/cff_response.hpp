// The study's figure of a rational basis (issue 25): |Cff(e^{jwTs})| of tuned theta against
// |P^-1|, the stage's exact inverse, with the best polynomial of the numerator functions beside
// it. The numbers only (no I/O); ffrig-study writes them to cff_response.csv and
// scripts/cff_plots.py draws cff_response.png.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "ffrig/rig_config.hpp"

namespace ffrig::study {

/// A theta the figure shows, with its legend name ("theta0", "prop", ...).
using NamedTheta = std::pair<std::string, Eigen::VectorXd>;

struct CffResponse {
  std::vector<double> frequency;              ///< [Hz], log-spaced, 1 Hz up to just below Nyquist
  std::vector<double> inverse_plant;          ///< |P^-1(e^{jwTs})| of the true plant
  std::vector<std::string> names;             ///< of the rational lines, numbered as `rational`
  std::vector<std::vector<double>> rational;  ///< |B(theta)/A(theta)| per named theta
  std::vector<double> polynomial;             ///< |sum_i psi_i theta_poly,i|
  Eigen::VectorXd theta_polynomial;           ///< theta_poly (numerator functions only)
};

/// The numerator functions alone (the polynomial basis) fitted to the stage: theta_poly
/// minimises ||e(theta)||^2 of the noise-free task, e = S r - S P (Psi theta) r. That is the
/// fixed point of the polynomial basis's `opt` (and noise-free `ls`) iteration on this
/// reference: the best a polynomial feedforward does on it.
/// @throws ConfigError if the task excites the numerator functions too little to fit them.
Eigen::VectorXd polynomial_fit(const RigConfig& rig);

/// The figure's lines at `points` frequencies. Every theta must have rig.basis.size() entries.
/// @throws ConfigError for a polynomial basis (nothing rational to show) or a wrong theta size.
CffResponse cff_response(const RigConfig& rig, const std::vector<NamedTheta>& thetas,
                         std::size_t points = 400);

}  // namespace ffrig::study
