// The whole rig's configuration as plain values, with the paper's setup (Sect. VI) as the
// default. Loaded from one TOML file by ffrig_config; this header does no I/O.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/plant.hpp"
#include "ffrig/reference.hpp"
#include "ffrig/stop_rule.hpp"
#include "ffrig/update_limits.hpp"

namespace ffrig {

/// Which true system the plant emulator runs.
enum class PlantForm {
  kExact,         ///< P = 1 / (Psi theta0): theta0 exactly in the model set (default)
  kPaperRounded,  ///< the paper's printed coefficients
  kCustom,        ///< any rational P from the config
};

struct RigConfig {
  double Ts = 5e-4;            ///< [s] sample time
  std::size_t samples = 6000;  ///< N, samples per task
  std::uint64_t seed = 1;      ///< fixes every noise sample of the session
  std::int64_t tasks = 8;      ///< tasks in a session
  /// Bounds on samples and tasks (resource limits, checked by the loader before allocating).
  std::int64_t max_samples = 10'000'000;
  std::int64_t max_tasks = 100'000;
  Basis basis;                 ///< psi_a, psi_s by default
  Eigen::VectorXd theta0;      ///< true parameters (define the exact plant)
  Eigen::VectorXd theta_init;  ///< theta^0 of a session
  PlantForm plant_form = PlantForm::kExact;
  TransferFunction custom_plant;  ///< P for PlantForm::kCustom
  TransferFunction feedback;      ///< Cfb
  NoiseConfig noise;
  ReferenceConfig reference;
  EstimatorConfig estimator;
  UpdateLimits limits;
  StopRule stop;  ///< [tuning] stop, stop_level
  /// A multi-axis stage ([[axes]], mimo_config.hpp); empty: the one-axis stage above. With it,
  /// the one-axis members that the axes replace (basis, theta0, theta_init, the limits' bounds,
  /// the plant) keep the paper's defaults and are not used.
  std::optional<MimoConfig> mimo;
};

/// The paper's simulation setup: Ts = 0.5 ms, psi_a and psi_s, theta0 = [22, 3e-5],
/// theta_init = [16, 1e-5], exact plant, the paper's Cfb, S H = 1 noise with lambda = 2.5e-8,
/// the default 3rd-order reference, `prop`.
RigConfig paper_setup();

/// The true P the emulator runs for this config.
TransferFunction true_plant(const RigConfig& config);
/// The plant emulator's long double plant (plant.hpp) for a rational basis' exact plant; none
/// otherwise (every polynomial result, and a custom plant, stays bit for bit).
std::optional<ExtendedPlant> extended_plant(const RigConfig& config);
/// Cfb, the basis and the true plant, for the estimators.
LoopModel loop_model(const RigConfig& config);
/// r(k), k = 0..N-1. @throws ConfigError if the setpoint does not fit in a task.
std::vector<double> reference_signal(const RigConfig& config);
/// Checks sizes and ranges across sections (theta sizes vs basis, limits, ...).
/// @throws MisconfiguredKey (config_location.hpp): the message and the keys to blame for it.
void validate(const RigConfig& config);

}  // namespace ffrig
