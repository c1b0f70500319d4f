// The study's files in its output folder, and reading them back for `ffrig-study merge`:
//   theta.csv method,realization,iteration,theta_<name>...,tasks,updates,data_std_<name>...,failed
//   summary.json    per method per iteration: mean, std, theory_std, bias_z, coverage, ...
//   reference.csv   t,r
//   worst_case.csv  t, then per method <m>_wc, <m>_mean, <m>_wc_reference (e in metres)
//   report.md       Table I: theory vs Monte Carlo std, bias, coverage, ls bias
//   config.toml     the rig config the study ran (merge re-reads it)
// Numbers are written in shortest round-trip form, so a merge reproduces a run exactly.
#pragma once

#include <future>
#include <string>
#include <vector>

#include "ffrig/study/cff_response.hpp"
#include "ffrig/study/statistics.hpp"
#include "ffrig/study/update_warnings.hpp"

namespace ffrig::study {

/// What a study needs besides its rows: settings, the rig config's text and the overrides the
/// command line applied to it.
struct StudyRecord {
  StudySettings settings;
  std::string config_text;  ///< TOML of the rig config
  std::size_t samples = 0;  ///< N actually used (after --samples)
  std::uint64_t seed = 0;   ///< seed actually used (after --seed)
};

/// Writes every output file but the figures into `dir` (created if missing).
/// @throws Error naming the file that could not be written.
/// {name: {"title": ..., "colour": "#rrggbb"}} of each method from the instrument table, as
/// JSON at `path` (the flexibility study's instruments.json, for flexibility_plots.py).
void write_instruments_json(const std::string& path, const std::vector<Method>& methods);
void write_outputs(const std::string& dir, const StudyRecord& record, const RigConfig& rig,
                   const std::vector<ThetaRow>& rows, const StudySummary& summary);

/// Writes dir/cff_response.csv: frequency_hz, inverse_plant, rational_<name> per theta,
/// polynomial (magnitudes; cff_response.hpp). @throws Error if it cannot be written.
void write_cff_response_csv(const std::string& dir, const CffResponse& response);

/// Writes theta.csv: method,realization,iteration,theta_<name>...,tasks,updates,
/// data_std_<name>...,failed,converged_after. @throws Error if it cannot be written.
void write_theta_csv(const std::string& path, const std::vector<std::string>& names,
                     const std::vector<ThetaRow>& rows);
/// Reads theta.csv. @throws Error naming file and line on malformed input.
std::vector<ThetaRow> read_theta_csv(const std::string& path,
                                     const std::vector<std::string>& names);
/// Reads the "study" section of summary.json and the config.toml next to it.
StudyRecord read_record(const std::string& dir);

/// The short table printed at the end of a run: per method mean +- std at the last iteration,
/// theory std and the ratio of each std to opt's.
std::string final_table(const StudySummary& summary, const StudySettings& settings);

}  // namespace ffrig::study

namespace ffrig::study {

/// The rig config a record describes: its TOML with N and the seed the study used.
/// @throws ConfigError for an invalid config.
RigConfig rig_from_record(const StudyRecord& record);

/// The record's diagnosed realizations (StudySettings::diagnose, update_warnings.hpp) on a
/// thread of their own. They need no row of the study: ffrig-study starts them beside its
/// Monte Carlo and hands them to finish_study.
std::future<std::vector<UpdateWarnings>> start_diagnosis(const StudyRecord& record);

/// Summarizes rows and writes every output file but the figures; returns the summary.
/// `diagnosis`: start_diagnosis(record) started earlier, or null to run it here (beside the
/// summary). `feedback`: lab::config_feedback_checks of the record's config computed earlier,
/// or null to compute them here.
StudySummary finish_study(const std::string& dir, const StudyRecord& record,
                          const std::vector<ThetaRow>& rows,
                          std::future<std::vector<UpdateWarnings>>* diagnosis = nullptr,
                          const FeedbackChecks* feedback = nullptr);

/// Slices of one study (same config, seed, N, methods, iterations), read back and combined:
/// the record of the union (which must be one contiguous range without overlap) and all rows
/// in canonical order. @throws Error naming the slice that does not fit.
struct MergedStudy {
  StudyRecord record;
  std::vector<ThetaRow> rows;
};
MergedStudy merge_slices(const std::vector<std::string>& dirs);

}  // namespace ffrig::study
