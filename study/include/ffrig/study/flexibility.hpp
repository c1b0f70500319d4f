// Task flexibility, against ILC: each method learns on the training reference A task after
// task, and after every task what it has learned is run frozen on A and on other references B
// (same plant, Cfb, noise and task length). The methods: the data-driven IV tuners (through the
// in-process session, no model), and two model-based ILC baselines, each with the true model and
// with one whose masses are off by +-mass_error: norm-optimal ILC (a free signal f of N
// samples) and ILC with the same basis functions (theta). No I/O; the writers are in
// flexibility_outputs.hpp.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/ilc.hpp"
#include "ffrig/reference.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::study {

/// A reference to evaluate on, and the name it goes by in the outputs.
struct NamedReference {
  std::string name;
  ReferenceConfig reference;
};

struct FlexibilitySettings {
  /// IV methods (the data-driven tuners), run by InProcessSession.
  std::vector<Method> methods = {Method::kProposed};
  /// Training tasks on A; evaluations after 0 .. tasks tasks.
  int tasks = 10;
  /// Noise realizations; reported numbers are means over them.
  std::uint64_t realizations = 10;
  /// The model error of the ILC baselines' perturbed models: masses (1 +- mass_error) times
  /// the true ones, i.e. P_model = P / (1 +- mass_error).
  double mass_error = 0.2;
  /// Norm-optimal ILC's weights (ilc.hpp); dimensionless.
  NormOptimalWeights weights;
};

/// Mean over the realizations of one method's error after `tasks` training tasks on A, run on
/// `reference` [m]. On A itself, with noise: the error of training task `tasks` (the next one).
struct FlexibilityRow {
  std::string method;               ///< an IV method's name, or ilc_no / ilc_bf with a model suffix
  std::string reference;            ///< "A" (training) or an evaluation reference's name
  int tasks = 0;                    ///< training tasks run on A before this one
  double rms = 0.0, max_abs = 0.0;  ///< with the task's noise
  double rms_ref = 0.0, max_abs_ref = 0.0;  ///< its reference-induced part (noise-free)
};

/// The model labels of the ILC baselines: "" (true model), "_m+20" and "_m-20" (for 0.2).
std::vector<std::string> ilc_model_labels(double mass_error);

/// Largest N for norm-optimal ILC's dense N x N matrices (about 5 of them, 8 N^2 bytes each).
constexpr std::size_t kMaxNormOptimalSamples = 6000;

/// Runs all methods. Rows are ordered by method (IV methods, then ilc_no, then ilc_bf, each with
/// its models), then reference (A first), then tasks.
/// @throws ConfigError for an invalid config, a reference that does not fit in a task, or
/// N > kMaxNormOptimalSamples.
std::vector<FlexibilityRow> run_flexibility(const RigConfig& rig,
                                            const std::vector<NamedReference>& others,
                                            const FlexibilitySettings& settings);

}  // namespace ffrig::study
