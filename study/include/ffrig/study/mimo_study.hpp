// The simulation study on a multi-axis stage (issue 26): Monte Carlo realizations of the tuning
// of every theta entry together, per instrument, over the core's MimoLoop and
// estimate_mimo_update (mimo_loop.hpp, mimo_estimator.hpp). The same ThetaRows and statistics as
// the one-axis study (monte_carlo.hpp, statistics.hpp), theta stacked in CffStructure's order;
// realization l's task t draws axis c's noise from axis_stream_seed(seed, c, l, t) whatever the
// thread count. An update is applied as it comes (theta^{j+1} = theta_next: no update limits or
// stop rule, which the multi-axis session does not have); one that cannot be computed keeps
// theta^j and counts as failed. No I/O here (mimo_outputs.hpp writes the files).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/statistics.hpp"

namespace ffrig::study {

/// Everything a multi-axis study runs on (from a multi-axis config, or built in code).
struct MimoStudySetup {
  MimoLoopModel model;  ///< Cfb, the structure of Cff, the true stage P (true_plant), axis names
  /// P in long double for a rational entry's exact stage (mimo_extended_plant), else empty.
  ExtendedStage extended_plant;
  MimoNoise noise;
  std::vector<std::vector<double>> reference;  ///< r_a(k) of every axis, N samples each
  Eigen::VectorXd theta0;                      ///< the true theta (P = Cff(theta0)^-1)
  Eigen::VectorXd theta_init;
  EstimatorConfig estimator;  ///< its method is set per method of the study
  double Ts = 0.0;
  std::uint64_t seed = 0;
  std::size_t axes() const { return model.axes(); }
  std::size_t samples() const { return reference.empty() ? 0 : reference[0].size(); }
  /// Every parameter's name in theta's order (CffStructure::names with the axes' names).
  std::vector<std::string> names() const;
  /// Every parameter's unit in theta's order (each entry's Basis::units).
  std::vector<std::string> units() const;
};

/// @throws ConfigError for sizes that do not fit (theta, reference, true stage, lambda).
void validate(const MimoStudySetup& setup);

/// Runs the study: rows ordered by (method as in settings.methods, realization, iteration)
/// whatever settings.threads. @throws ConfigError for an invalid setup or settings.
std::vector<ThetaRow> run_mimo_study(const MimoStudySetup& setup, const StudySettings& settings,
                                     const ProgressFn& progress = {});

/// Fig. 5-6 of one method: the task after the first update run with the worst-case
/// realization's theta^1 and with the mean theta^1, both with that realization's noise of the
/// task, and the worst case noise-free (its reference-induced part); e per axis [axis][k].
struct MimoWorstCase {
  WorstCase common;  ///< method, realization, distance, iteration, task, theta_wc, theta_mean
  std::vector<std::vector<double>> e_wc, e_mean, e_wc_reference;
};

struct MimoStudySummary {
  /// names, theta0, theta_init, Ts, samples, methods (Table I's analogue in theory_std, the
  /// covariance of theta-hat itself; theory_note says why where it does not apply); lambda is
  /// the root mean square of the axes' lambda, worst_cases empty (see below).
  StudySummary summary;
  std::vector<std::string> axis_names;
  std::vector<double> lambda;                  ///< [m] per axis
  std::vector<std::vector<double>> reference;  ///< r_a(k) per axis
  std::vector<MimoWorstCase> worst_cases;
  /// The one-axis form of axis a for Fig. 5-6 (figure_data.hpp): summary with axis a's
  /// reference and errors as worst_cases.
  StudySummary axis_view(std::size_t axis) const;
};

/// The statistics of every method, update and entry from the rows, and the worst cases.
/// @throws ConfigError if the rows do not cover every realization and iteration of a method.
MimoStudySummary summarize_mimo(const MimoStudySetup& setup, const StudySettings& settings,
                                const std::vector<ThetaRow>& rows);

/// Why Table I's analogue is not there for `method` ("" if it is).
std::string mimo_theory_unavailable(Method method);

}  // namespace ffrig::study
