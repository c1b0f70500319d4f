// The flexibility study's outputs: flexibility.csv (every row), a Markdown section for
// report.md and a short table for the terminal. The figure is scripts/flexibility_plots.py's.
#pragma once

#include <string>
#include <vector>

#include "ffrig/study/flexibility.hpp"

namespace ffrig::study {

/// Where an evaluation reference came from, for the report.
struct ReferenceSource {
  NamedReference reference;
  std::string file;  ///< the config it was read from ("" for A: the study's own config)
};

/// Writes out/flexibility.csv: method, reference, tasks, rms_e, max_e, rms_e_ref, max_e_ref [m].
/// @throws Error if the file cannot be written.
void write_flexibility_csv(const std::string& out, const std::vector<FlexibilityRow>& rows);

/// The report section: the references, then per reference the error after 1 and after all
/// training tasks for every method.
std::string flexibility_markdown(const std::vector<FlexibilityRow>& rows,
                                 const std::vector<ReferenceSource>& references,
                                 const FlexibilitySettings& settings, std::size_t samples,
                                 double lambda);

/// The whole flexibility study for ffrig-study --evaluate-on: the references are read from
/// `files` (only their [reference] section is used; named by file stem), the methods run on
/// `rig` (A: its own reference), then flexibility.csv is written to `out` and the report section
/// appended to out/report.md. Returns the terminal table.
/// @throws ConfigError for a bad file or reference; Error if the outputs cannot be written.
std::string run_flexibility_study(const RigConfig& rig, const std::vector<std::string>& files,
                                  const FlexibilitySettings& settings, const std::string& out);

/// rms of the reference-induced error after all training tasks, method by reference.
std::string flexibility_table(const std::vector<FlexibilityRow>& rows,
                              const FlexibilitySettings& settings);

}  // namespace ffrig::study
