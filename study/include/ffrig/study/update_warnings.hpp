// The per-update warnings of a study (issue 17): the model-set diagnostics (residual RMS against
// the expected level, whiteness, correlation with the instrument and with r:
// residual_diagnostics.hpp), the bootstrap that did not settle and updates that failed, per
// method, counted over the updates of the diagnosed realizations.
//
// The study's own Monte Carlo runs without the per-update diagnostics (they cost about twice the
// update itself); diagnose_realizations runs the first few realizations of the study's range
// again with them on. Its theta are run_study's (deterministic: config, seed and realization
// fix a run), so the warnings are those of the study's own updates of these realizations.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/study/monte_carlo.hpp"

namespace ffrig::study {

/// One update's warnings and diagnostics numbers (computed == false if it has none).
struct UpdateWarnings {
  Method method = Method::kProposed;
  std::uint64_t realization = 0;
  std::int64_t task = 0;
  ModelSetDiagnostics diagnostics;
  std::vector<std::string> warnings;  ///< the update's, or why it failed
};

/// Realizations first .. first + count - 1 of every method of `settings`, with the model-set
/// diagnostics on; every update's warnings in order (method, realization, task).
std::vector<UpdateWarnings> diagnose_realizations(const RigConfig& rig,
                                                  const StudySettings& settings,
                                                  std::uint64_t first, std::size_t count);

/// One kind of warning of one method: how many updates raised it and the worst of them.
struct WarningKind {
  std::string kind;   ///< the warning's text up to its first number, without the method prefix
  int updates = 0;    ///< updates that raised it
  std::string worst;  ///< the worst update's whole warning (its numbers)
  std::uint64_t worst_realization = 0;
  std::int64_t worst_task = 0;
  /// The number that ranks them, named by worst_value_name: the whiteness test's p (the least
  /// is worst), a correlation's max |s| or the RMS ratio (the farthest from 1 is worst); NaN
  /// for kinds without one (the first is kept).
  double worst_value = 0;
  std::string worst_value_name;
};

struct MethodWarnings {
  Method method = Method::kProposed;
  std::vector<std::uint64_t> realizations;  ///< those diagnosed
  int updates = 0;                          ///< diagnosed updates
  int updates_with_warnings = 0;
  std::vector<WarningKind> kinds;  ///< in order of first appearance
};

/// The updates of `log` counted per method (in `methods`' order) and kind of warning.
std::vector<MethodWarnings> count_warnings(const std::vector<UpdateWarnings>& log,
                                           const std::vector<Method>& methods);

/// Console lines: one per method ("prop: 10 updates of realization 0 diagnosed: no warnings",
/// or each kind with its count and worst number).
std::vector<std::string> describe(const std::vector<MethodWarnings>& warnings);

}  // namespace ffrig::study
