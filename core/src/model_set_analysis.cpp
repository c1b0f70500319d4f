// The model-set part of an update (model_set_analysis.hpp).
#include "ffrig/model_set_analysis.hpp"

#include <fmt/format.h>

#include "ffrig/basis_advice.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/residual_diagnostics.hpp"
#include "ffrig/residual_whitening.hpp"

namespace ffrig {

NoiseColour analyse_model_set(const LoopModel& model, const EstimatorConfig& config,
                              const Instrument& instrument, const TaskData& task,
                              const Eigen::VectorXd& delta, const Eigen::MatrixXd& z, Update& u) {
  if (config.noise_max_order == 0 && !config.diagnostics.enabled) return NoiseColour{};
  NoiseColour colour;
  // The covariance's AR colour (an order-0 fit is the S H = 1 sandwich: not needed then).
  if (config.noise_max_order > 0) {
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
    colour = fit_noise_colour(
        eps_hat.data(), eps_hat.size(), config.noise_max_order,
        sensitivity_coloured(config.noise_model) ? 0 : config.covariance_lag_window);
    u.noise_order = colour.order();
  }
  if (!config.diagnostics.enabled) return colour;
  // The tests on the residual whitened by its known colour (residual_whitening.hpp).
  std::vector<double> w;
  try {
    w = whitened_residual(model, config.noise_model, config.noise_filter, task, delta);
  } catch (const Error& e) {
    u.warnings.push_back(
        fmt::format("{}: model set: no residual analysis: {}", instrument.name, e.what()));
    return colour;
  }
  const std::size_t before = u.warnings.size();
  u.diagnostics = diagnose_residual(w, z, task.r, model.basis.names(), config.diagnostics,
                                    instrument.name, u.warnings);
  // What the correlation warnings mean for the basis, in words (basis_advice.hpp).
  advise_on_model_set_warnings(w, task.r, model.basis, before, u.warnings);
  return colour;
}

}  // namespace ffrig
