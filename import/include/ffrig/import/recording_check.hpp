// From a recording to the task data the tuner estimates from, with every check the tuner cannot
// make on a task file: finite values, equal lengths, a uniform time column whose Ts is the
// config's (the basis and Cfb are discrete-time at that Ts), e = r - y where e is recorded, r and
// y on the same scale (units), theta of the basis's size, and r against the config's reference
// where that is asked for. No I/O: the readers and the writer are elsewhere.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/import/recording.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig::import {

/// Whether r must be the config's reference ([reference] of the config, sampled at Ts).
enum class ReferenceRule {
  kRecorded,  ///< r is what was recorded; the task file says whether it is the config's
  kConfig,    ///< r must be the config's reference (e.g. theta goes back to a target that runs it)
};

struct ImportSettings {
  Eigen::VectorXd theta;     ///< theta^j Cff ran with during the recording (--theta)
  std::optional<double> Ts;  ///< [s] --ts; else from the time column
  std::int64_t task = 0;     ///< task id of the task file
  /// Relative tolerance on each step of the time column (against Ts) and on Ts against the
  /// config's: clocks written as float32 or in microseconds round their steps.
  double ts_tolerance = 1e-3;
  /// |e - (r - y)| allowed, relative to max |r|.
  double e_tolerance = 1e-6;
  ReferenceRule reference = ReferenceRule::kRecorded;
  /// |r - r_config| allowed, relative to max |r_config|.
  double reference_tolerance = 1e-6;
  /// Units: the values of r, y, e are multiplied by these as they are read (e.g. 1e-3 for mm).
  double r_scale = 1.0, y_scale = 1.0, e_scale = 1.0;
  /// Refuse r and y whose scales differ by more than kScaleError (units off by 1e3).
  bool scale_check = true;
};

/// rms(y)/rms(r) outside [1/kScaleError, kScaleError]: refused (a unit error: mm against m);
/// outside [1/kScaleWarning, kScaleWarning]: a warning (a servo's y follows r closely).
inline constexpr double kScaleError = 30.0;
inline constexpr double kScaleWarning = 2.0;

struct ImportedTask {
  TaskData data;
  double Ts = 0;                  ///< [s] the config's Ts (the recording's agrees with it)
  bool config_reference = false;  ///< r is the config's reference (within the tolerance)
  std::string reference_text;     ///< for task_start_t.reference
  std::vector<std::string> warnings;
};

/// @throws ImportError naming the file, the column or variable and the row.
ImportedTask check_recording(const Recording& rec, const ImportSettings& settings,
                             const RigConfig& config, const std::string& config_name);

/// "22,3e-05" -> [22, 3e-05], each entry with strtod (exact for shortest round-trip text).
/// @throws ImportError naming `what` and the entry.
Eigen::VectorXd parse_number_list(const std::string& text, const std::string& what);
/// One number, strictly (the whole text). @throws ImportError naming `what`.
double parse_number(const std::string& text, const std::string& what);

}  // namespace ffrig::import
