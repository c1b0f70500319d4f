// How often each of ffrig's alarms fires (issue 31): the model-set tests of every update
// (residual_diagnostics.hpp), two instruments disagreeing beyond their intervals and the stop
// rule's Wald test (stop_rule.hpp), counted over Monte Carlo realizations of one stage. On a
// stage in the model set with the noise as stated the counts are the alarms' sizes (each should
// be at most its level within binomial sampling error); outside the model set they are its power.
//
// Per realization l: `prop` and `m1` each run `tasks` tasks from theta_init, every update applied
// (no limits guard: the alarms, not the guard, are measured), the first update counted apart
// from the later ("converged") ones; one more `prop` update from theta0 itself gives the stop
// rule's null at the first update (theta^j = theta0 exactly). Deterministic: config, seed and
// realizations fix every count.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ffrig/rig_config.hpp"

namespace ffrig::study {

/// Rejections of one alarm among the updates it was evaluated on.
struct AlarmCount {
  std::size_t rejections = 0, trials = 0;
  void add(bool rejected) { ++trials, rejections += rejected ? 1 : 0; }
};

/// Clopper-Pearson (exact binomial) interval for k of n at confidence 1 - alpha.
struct Interval {
  double low = 0, high = 1;
};
Interval clopper_pearson(std::size_t k, std::size_t n, double alpha = 0.05);

/// One alarm: its name, its level, its counts at the first update and once converged.
struct AlarmRow {
  std::string alarm;
  double level = 0;
  AlarmCount first, converged;
};

struct AlarmCalibration {
  std::vector<AlarmRow> rows;
  std::size_t realizations = 0;
  int tasks = 0;
  std::size_t failed_updates = 0;  ///< updates that threw (not counted in any row)
};

/// The counts over realizations 0 .. realizations - 1 with `tasks` tasks each (>= 2).
/// @throws ConfigError for tasks < 2 or no realizations.
AlarmCalibration calibrate_alarms(const RigConfig& rig, std::size_t realizations, int tasks);

/// A Markdown table of `c` (rates with 95 % Clopper-Pearson intervals), headed by `title`.
std::string alarm_table(const std::string& title, const AlarmCalibration& c);

}  // namespace ffrig::study
