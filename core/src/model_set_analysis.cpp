// The model-set part of an update (model_set_analysis.hpp).
#include "ffrig/model_set_analysis.hpp"

#include <fmt/format.h>

#include "ffrig/errors.hpp"
#include "ffrig/residual_diagnostics.hpp"

namespace ffrig {

NoiseColour analyse_model_set(const LoopModel& model, const EstimatorConfig& config,
                              const Instrument& instrument, const TaskData& task,
                              const Eigen::VectorXd& delta, const Eigen::MatrixXd& z, Update& u) {
  if (config.noise_max_order == 0 && !config.diagnostics.enabled) return NoiseColour{};
  std::vector<double> eps_hat;
  try {
    eps_hat = model_set_output_error(model, task, delta);
  } catch (const UnstableFilterError& e) {
    u.warnings.push_back(
        fmt::format("{}: model set: no residual analysis and the S H = 1 covariance: {}",
                    instrument.name, e.what()));
    return NoiseColour{};
  }
  // The lag window's autocovariance only where the covariance uses it (estimator.hpp).
  const NoiseColour colour =
      fit_noise_colour(eps_hat.data(), eps_hat.size(), std::max(config.noise_max_order, 0),
                       sensitivity_coloured(config.noise_model) ? 0 : config.covariance_lag_window);
  u.noise_order = colour.order();
  if (config.diagnostics.enabled)
    u.diagnostics = diagnose_residual(eps_hat, colour, z, task.r, model.basis.names(),
                                      config.diagnostics, instrument.name, u.warnings);
  return colour;
}

}  // namespace ffrig
