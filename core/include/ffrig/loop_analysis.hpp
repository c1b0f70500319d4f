// Feedback checks of the loop L = P Cfb before a session: the sensitivity S = 1/(1+L) and the
// complementary sensitivity T = L/(1+L) on the unit circle up to Nyquist, the modulus margin
// 1/max|S|, the gain and phase margins with their crossover frequencies, max|S| and max|T|, and
// warnings past the conventional limits. Pure math: no I/O.
//
// The grid (loop_frequency_grid): f = 0 and a logarithmic grid of 2000 points per decade from
// 1e-5 f_N up to the Nyquist frequency f_N = 1/(2 Ts) inclusive. Neighbours differ by 0.115 %, so
// a resonance peak of damping zeta (half-power width 2 zeta in relative frequency) gets about
// 17 zeta / 0.01 points: ten or more for zeta >= 0.006, and the largest grid value is then
// refined by a golden-section search between its neighbours. Crossovers are sign changes between
// neighbours, located by bisection to machine precision; two crossovers within one 0.115 % step
// would cancel and are not seen, nor is one below 1e-5 f_N.
#pragma once

#include <cmath>
#include <complex>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// The conventional limits past which feedback_checks warns (Skogestad & Postlethwaite,
/// "Multivariable Feedback Control", Sect. 2.4.3: M_S < 2, GM > 2, PM > 30 deg).
struct FeedbackLimits {
  double max_sensitivity = 2.0;      ///< [-] max|S| above this (6 dB) warns
  double min_gain_margin_db = 6.0;   ///< [dB] |GM| in dB below this warns (GM = 2)
  double min_phase_margin_deg = 30;  ///< [deg] PM below this warns
};

/// L, S and T of one loop on a grid of frequencies.
struct LoopResponse {
  std::vector<double> f;                ///< [Hz] 0 < f <= f_N (f = 0 allowed: L = inf there)
  std::vector<std::complex<double>> L;  ///< P Cfb (inf at a pole of L on the unit circle)
  std::vector<std::complex<double>> S;  ///< 1 / (1 + L)
  std::vector<std::complex<double>> T;  ///< L / (1 + L)
};

/// A frequency where |L| = 1 (gain crossover) or arg L = -180 deg (phase crossover).
struct LoopCrossover {
  double f = 0.0;     ///< [Hz]
  double margin = 0;  ///< gain crossover: phase margin [deg]; phase crossover: 1/|L| [-]
};

struct FeedbackChecks {
  double Ts = 0.0;                  ///< [s]
  double nyquist = 0.0;             ///< [Hz] 1/(2 Ts)
  std::size_t grid_points = 0;      ///< frequencies evaluated (loop_frequency_grid)
  bool closed_loop_stable = false;  ///< every root of den_P den_C + num_P num_C inside |z| = 1
  double closed_loop_max_pole = 0;  ///< [-] largest |pole| of the closed loop
  double max_sensitivity = 0;       ///< [-] max|S|
  double f_max_sensitivity = 0;     ///< [Hz] where
  double modulus_margin = 0;        ///< [-] 1/max|S|: the least distance of L to -1
  double max_complementary = 0;     ///< [-] max|T|
  double f_max_complementary = 0;   ///< [Hz] where
  /// [-] 1/|L| at the phase crossover whose |GM| in dB is least (< 1: a gain *reduction* by that
  /// factor reaches -1); +inf if L never crosses the negative real axis up to Nyquist.
  double gain_margin = std::numeric_limits<double>::infinity();
  double f_gain_margin = std::numeric_limits<double>::quiet_NaN();  ///< [Hz] NaN if none
  /// [deg] the least 180 + arg L (in (-180, 180]) over the gain crossovers; +inf if |L| never
  /// crosses 1 up to Nyquist.
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double f_phase_margin = std::numeric_limits<double>::quiet_NaN();  ///< [Hz] NaN if none
  std::vector<LoopCrossover> gain_crossovers;                        ///< every |L| = 1, ascending f
  std::vector<LoopCrossover> phase_crossovers;  ///< every arg L = -180 deg, ascending f
  FeedbackLimits limits;
  std::vector<std::string> warnings;  ///< one sentence per limit passed, with the numbers
};

/// 0 and 2000 points per decade from 1e-5 f_N to f_N = 1/(2 Ts) (the header says why).
/// @throws ConfigError if Ts is not finite and > 0.
std::vector<double> loop_frequency_grid(double Ts);

/// L = P C, S and T at the frequencies `f` [Hz] (each in [0, 1/(2 Ts)]), evaluated from the
/// polynomials (S = D/(D + N), T = N/(D + N) with L = N/D) in extended precision, so S and T are
/// finite at a pole of L (the plant's integrators at f = 0).
LoopResponse loop_response(const TransferFunction& plant, const TransferFunction& controller,
                           double Ts, const std::vector<double>& f);

/// The feedback checks of L = P C on loop_frequency_grid(Ts).
FeedbackChecks feedback_checks(const TransferFunction& plant, const TransferFunction& controller,
                               double Ts, const FeedbackLimits& limits = {});

/// The checks as lines for a console: the margins with their frequencies, then the warnings.
std::vector<std::string> describe(const FeedbackChecks& checks);

/// 20 log10(x).
inline double to_db(double x) { return 20.0 * std::log10(x); }

}  // namespace ffrig
