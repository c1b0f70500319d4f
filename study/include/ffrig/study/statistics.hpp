// What the study shows: per method and iteration the Monte Carlo mean and spread of theta, the
// spread Table I predicts, bias and coverage; and the servo error of the first update's
// worst-case and mean iterate (Fig. 5-6). Computed from ThetaRows alone (plus the rig config for
// theory and the worst-case tasks), so a merge of slices gives the same numbers as one run.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/loop_analysis.hpp"
#include "ffrig/study/monte_carlo.hpp"
#include "ffrig/study/update_warnings.hpp"

namespace ffrig::study {

/// Two-sided 95% quantile of N(0, 1), as the core's ci95 uses.
constexpr double kZ95 = 1.959963984540054;

struct IterationStats {
  int iteration = 0;
  int updates = 0;
  std::int64_t tasks = 0;
  std::size_t realizations = 0;  ///< m
  /// mean, std, bias_z and coverage run over the realizations whose update at this iteration
  /// was applied (theta^{j+1} with its interval; a kept theta of the stop rule counts at
  /// theta^j): an update that failed, or that the guard or [limits] refused, is left out (the
  /// refused ones. estimates are in ThetaRow::refused_theta). applied counts them.
  std::size_t applied = 0;
  Eigen::VectorXd mean;          ///< theta-bar
  Eigen::VectorXd std;           ///< sample std over the applied updates (applied - 1)
  Eigen::VectorXd iterate_mean;  ///< mean of theta as the sessions hold it (refused: theta^j)
  /// sqrt(diag(P_IV / N)) of Table I generalised (theory.hpp) at this iteration's mean iterate,
  /// the first update's coloured residual and the config's noise model included; absent for
  /// iteration 0, for `ls` and where theory_note says why.
  std::optional<Eigen::VectorXd> theory_std;
  /// Why theory_std is absent at an iteration with updates ("" otherwise).
  std::string theory_note;
  Eigen::VectorXd bias_z;         ///< (mean - theta0) / (std / sqrt(m)); NaN at iteration 0
  Eigen::VectorXd coverage;       ///< fraction of data-based 95% intervals holding theta0
  Eigen::VectorXd data_std_mean;  ///< mean over realizations of the data-based std
  std::size_t failures = 0;  ///< realizations whose update at this iteration failed or was refused
  std::size_t refused = 0;   ///< of those, computed and then refused
};

/// The stop rule over realizations: when each realization's tuning converged (the task of its
/// first statistically insignificant update) and theta there (theta^j of that update).
struct StopStats {
  double level = 0.05;
  std::size_t stopped = 0, never_stopped = 0;
  std::map<std::int64_t, std::size_t> histogram;  ///< stop task -> realizations
  double stop_task_mean = NAN, stop_task_median = NAN;
  Eigen::VectorXd theta_mean, theta_std;  ///< over the realizations that stopped
};

struct MethodStats {
  Method method = Method::kProposed;
  int tasks_per_update = 1;
  std::vector<IterationStats> iterations;
  StopStats stop;
};

/// Fig. 5-6: the task run with the first update theta^1 of the worst-case realization and with
/// the mean theta-bar^1, both with the worst-case realization's own noise of that task, so that
/// their difference is the reference-induced part alone.
struct WorstCase {
  Method method = Method::kProposed;
  std::uint64_t realization = 0;
  /// max_i |theta_i - theta0_i| / |theta0_i|: the largest relative deviation over parameters.
  double distance = 0.0;
  int iteration = 1;      ///< iteration holding the first update
  std::int64_t task = 0;  ///< task id whose noise the runs use (the task after the update)
  Eigen::VectorXd theta_wc, theta_mean;
  std::vector<double> e_wc, e_mean;    ///< [m] measured servo error
  std::vector<double> e_wc_reference;  ///< [m] noise-free e of theta_wc: its reference part
};

struct StudySummary {
  std::vector<std::string> names;
  Eigen::VectorXd theta0, theta_init;
  double Ts = 0.0;
  std::size_t samples = 0;
  double lambda = 0.0;
  std::vector<MethodStats> methods;
  std::vector<WorstCase> worst_cases;
  std::vector<double> reference;  ///< r(k)
  /// Pairs of instruments disagreeing beyond their intervals (disagreement.hpp); usually none.
  std::vector<std::string> disagreements;
  /// The per-update warnings of the diagnosed realizations, per method (update_warnings.hpp;
  /// finish_study fills it).
  std::vector<MethodWarnings> model_set;
  /// The feedback checks of the loop every realization runs (loop_analysis.hpp; finish_study).
  FeedbackChecks feedback;
};

/// @throws ConfigError if the rows do not cover every realization and iteration of a method.
StudySummary summarize(const RigConfig& rig, const StudySettings& settings,
                       const std::vector<ThetaRow>& rows);

/// Rows of one method grouped by iteration, realizations in ascending order (rows sorted).
using ByIteration = std::vector<std::vector<const ThetaRow*>>;
/// @throws ConfigError if an iteration does not have `realizations` rows.
ByIteration group(const StudySettings& s, Method method, const std::vector<ThetaRow>& rows,
                  std::size_t realizations);
/// Mean, std, bias and coverage of theta0 by the rows' 95 % intervals (theta -+ 1.96 data_std)
/// over the rows of one iteration; theory_std is left empty.
IterationStats iteration_stats(const std::vector<const ThetaRow*>& rows,
                               const Eigen::VectorXd& theta0);

/// Largest relative deviation max_i |theta_i - theta0_i| / |theta0_i|; where theta0_i = 0,
/// |theta_i| / scale_at_zero_i (the Monte Carlo std; entries with a scale of 0 or NaN are left
/// out).
double relative_distance(const Eigen::VectorXd& theta, const Eigen::VectorXd& theta0,
                         const Eigen::VectorXd& scale_at_zero);

}  // namespace ffrig::study
