// The files of a multi-axis study (mimo_study.hpp) in its output folder:
//   theta.csv      the one-axis study's columns, theta_<name> per entry's parameter
//                  (CffStructure::names: "a[x,y]" is the acceleration of the entry feeding
//                  drive x from reference y)
//   summary.json   per method, update and parameter: mean, std, bias, bias_z, coverage of the
//                  95 % intervals, data_std_mean and Table I's analogue (theory_std, or "n/a:
//                  <reason>"); the worst cases of Fig. 5-6 per axis
//   reference.csv  t, r_<axis>...
//   report.md      the coverage of every update and Table I's analogue against the Monte Carlo
//   config.toml    the config the study ran (when it came from one)
#pragma once

#include <string>
#include <vector>

#include "ffrig/study/mimo_study.hpp"
#include "ffrig/study/outputs.hpp"

namespace ffrig::study {

/// Writes every file above into `dir` (created if missing). @throws Error naming the file.
void write_mimo_outputs(const std::string& dir, const StudyRecord& record,
                        const MimoStudySetup& setup, const std::vector<ThetaRow>& rows,
                        const MimoStudySummary& summary);

/// summary.json's text (2-space indent, a newline at the end).
std::string mimo_summary_json(const StudyRecord& record, const MimoStudySummary& summary);

/// The coverage of every update as a Markdown table: a row per method and update, the range
/// over the parameters and the parameter at each end (what docs/multi-axis.md shows).
std::string mimo_coverage_table(const MimoStudySummary& summary);

/// The short table printed at the end of a run: per method and parameter the last update's
/// mean +- std, Table I's analogue and the coverage range over the updates.
std::string mimo_final_table(const MimoStudySummary& summary);

}  // namespace ffrig::study
