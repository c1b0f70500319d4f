// What a user can do when the basis cannot hold the stage (issue 25): the words added to a
// refusal for an unstable (Cfb + Cff(theta))^-1 and to the model-set warnings that say the
// reference drives an error the basis cannot produce. One place, so that the tuner, the
// in-process session, the rig's reports and the study say the same thing.
//
// Two cases a motion-control engineer tells apart:
//   - a flexible stage driven and measured at the motor: its anti-resonance is a pair of poles
//     of P^-1, which no polynomial holds; a polynomial fit approximates 1 / (1 + s^2 / w^2) by
//     1 - s^2 / w^2, so the highest-order coefficient comes out with the sign opposite to the
//     mass's, and then Cff(theta) has a real zero outside the unit circle and
//     (Cfb + Cff(theta))^-1 a pole there: a rational basis ([basis] denominator) holds it;
//   - a resonance measured behind the driven mass: P^-1 gains the resonance's polynomial, the
//     basis functions of the next differences hold it.
// The frequency where the gain from r to the whitened residual peaks (among those where r
// explains the residual) says where the error the basis misses lives, so that the user can hold
// it against the stage's known modes.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/errors.hpp"

namespace ffrig {

/// An unstable (Cfb + Cff(theta))^-1 (inverse_loop_filter): an UnstableFilterError, caught as
/// one everywhere, whose message goes on with unstable_loop_filter_advice().
class UnstableLoopFilterError : public UnstableFilterError {
 public:
  UnstableLoopFilterError(const std::string& filter, double max_pole_magnitude,
                          const std::string& advice)
      : UnstableFilterError(filter, max_pole_magnitude),
        message_(std::string(UnstableFilterError::what()) + ": " + advice) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

/// Ts as the basis' differences carry it: psi = (1 - q^-1)^n / Ts^n for some function of order
/// n >= 1 (checked tap by tap, to 1e-9 relative); 0 if no function is a difference.
double basis_sample_time(const Basis& basis);

/// Where the reference drives the residual: the frequency of the largest gain |S_wr| / S_rr
/// from r to the residual w among the frequencies where r explains it (coherence
/// |S_wr|^2 / (S_ww S_rr) > 0.5), by Welch (Hann window, segments of min(512, N) samples, half
/// overlapping; r less its line in each segment). A direct DFT per segment: about 1000 N
/// multiply-adds (6e6 for N = 6000; run only when a model-set test has failed).
struct ResidualPeak {
  bool found = false;    ///< false: no frequency where r explains the residual (or N < 8)
  double frequency = 0;  ///< [Hz] (with sample_time > 0), else [cycles / sample]
  double coherence = 0;  ///< at that frequency
};
ResidualPeak residual_peak(const std::vector<double>& w, const std::vector<double>& r,
                           double sample_time);

/// The advice appended to a model-set warning on correlation with r or the instrument, e.g.
/// "the residual is correlated with r near 60 Hz: the stage may need a rational basis ...".
std::string residual_advice(const ResidualPeak& peak, double sample_time);

/// Appends "; " + residual_advice(...) of the whitened residual `w` to each of warnings[from..]
/// that says the residual is correlated with r or the instrument (residual_diagnostics.cpp's
/// words); Ts from basis_sample_time(basis). The spectra only if one such warning is there.
void advise_on_model_set_warnings(const std::vector<double>& w, const std::vector<double>& r,
                                  const Basis& basis, std::size_t from,
                                  std::vector<std::string>& warnings);

/// The advice appended to the refusal of a theta whose (Cfb + Cff(theta))^-1 is unstable
/// (largest pole magnitude `pole`, >= 1): why, from the signs of theta over the basis ordered by
/// the length of psi_i, and what to do. The pole magnitude itself is in the error's own text.
std::string unstable_loop_filter_advice(const Basis& basis, const Eigen::VectorXd& theta,
                                        double pole);

}  // namespace ffrig
