#include "ffrig/rig_config.hpp"

#include <fmt/format.h>

#include <cmath>

#include "ffrig/config_location.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/instruments.hpp"

namespace ffrig {

RigConfig paper_setup() {
  RigConfig c;
  c.basis = Basis({acceleration_basis(c.Ts), snap_basis(c.Ts)});
  c.theta0 = Eigen::Vector2d(22.0, 3e-5);
  c.theta_init = Eigen::Vector2d(16.0, 1e-5);
  c.feedback = paper_feedback_controller();
  c.limits.lower = Eigen::Vector2d(0.0, 0.0);
  c.limits.upper = Eigen::Vector2d(1e3, 1e-2);
  // About 5 % of theta0: the floor of a step at and near theta = 0.
  c.limits.min_step = Eigen::Vector2d(1.0, 1e-6);
  // S H = 1: the model set's output error is eps itself (residual_diagnostics.hpp).
  c.estimator.diagnostics.expected_noise_rms = c.noise.lambda;
  return c;
}

TransferFunction true_plant(const RigConfig& config) {
  switch (config.plant_form) {
    case PlantForm::kExact:
      return exact_plant(config.basis, config.theta0);
    case PlantForm::kPaperRounded:
      return paper_rounded_plant();
    case PlantForm::kCustom:
      return config.custom_plant;
  }
  return exact_plant(config.basis, config.theta0);
}

std::optional<ExtendedPlant> extended_plant(const RigConfig& config) {
  if (!config.basis.rational() || config.plant_form != PlantForm::kExact) return std::nullopt;
  return exact_plant_extended(config.basis, config.theta0);
}

LoopModel loop_model(const RigConfig& config) {
  return LoopModel{config.feedback, config.basis, true_plant(config)};
}

std::vector<double> reference_signal(const RigConfig& config) {
  return sample_reference(ThirdOrderSetpoint(config.reference), config.Ts, config.samples).r;
}

namespace {

// limits_problem() names the key first: "[limits] lower has 3 entries", "[limits] lower[1] ..."
ConfigKey limits_key(const std::string& problem) {
  const std::string prefix = "[limits] ";
  if (problem.rfind(prefix, 0) != 0) return {"limits", ""};
  const std::size_t end = problem.find_first_of(" [", prefix.size());
  return {"limits", problem.substr(prefix.size(), end - prefix.size())};
}

[[noreturn]] void blame(std::vector<ConfigKey> keys, const std::string& message) {
  throw MisconfiguredKey(std::move(keys), message);
}

}  // namespace

void validate(const RigConfig& c) {
  const auto n = static_cast<Eigen::Index>(c.basis.size());
  if (n == 0) blame({{"basis", "functions"}}, "[basis]: no basis functions");
  if (!(c.Ts > 0) || !std::isfinite(c.Ts)) blame({{"rig", "Ts"}}, "[rig] Ts must be > 0");
  if (c.samples < 10) blame({{"rig", "samples"}}, "[rig] samples must be >= 10");
  if (c.tasks < 1) blame({{"rig", "tasks"}}, "[rig] tasks must be >= 1");
  // A size mismatch is the sized key's fault if the file gives it, else the basis's.
  if (c.theta0.size() != n)
    blame({{"plant", "theta0"}, {"basis", "functions"}, {"plant", ""}},
          fmt::format("[plant] theta0 has {} entries, the basis {}", c.theta0.size(), n));
  if (c.theta_init.size() != n)
    blame({{"tuning", "theta_init"}, {"basis", "functions"}, {"tuning", ""}},
          fmt::format("[tuning] theta_init has {} entries, the basis {}", c.theta_init.size(), n));
  if (const std::string l = limits_problem(c.limits, n); !l.empty())
    blame({limits_key(l), {"limits", ""}}, l);
  // theta_init drives the plant from the first sample: the guard's bounds apply to it too.
  if (const std::string t = outside_limits(c.limits, c.theta_init, c.basis.names()); !t.empty())
    blame({{"tuning", "theta_init"}, {"limits", ""}}, "[tuning] theta_init: " + t);
  // A rational Cff(theta_init) = B/A runs from the first sample: A must be stable.
  if (c.basis.rational()) {
    if (const TransferFunction a =
            TransferFunction(Polynomial({1.0}), c.basis.denominator_polynomial(c.theta_init));
        !a.is_stable())
      blame({{"tuning", "theta_init"}, {"basis", "denominator"}},
            fmt::format("[tuning] theta_init: A(theta_init) of Cff = B/A has a root of magnitude "
                        "{:.6f} (on or outside the unit circle): Cff would be unstable; choose "
                        "theta_init's denominator entries smaller (theta_a = 0 is always stable)",
                        a.max_pole_magnitude()));
    // Every rational instrument filters the task's y by (Cfb + Cff(theta_init))^-1: unstable,
    // no update could ever be computed, and the session would run its tasks for nothing.
    if (c.feedback.strictly_proper()) {
      try {
        inverse_loop_filter(LoopModel{c.feedback, c.basis, std::nullopt}, c.theta_init);
      } catch (const Error& e) {
        blame({{"tuning", "theta_init"}, {"feedback", ""}},
              fmt::format("[tuning] theta_init: no update could be computed from a task run with "
                          "it: {}",
                          e.what()));
      }
    }
  }
  if (!c.feedback.strictly_proper())
    blame({{"feedback", "num"}, {"feedback", ""}},
          "[feedback] Cfb must be strictly proper (num[0] = 0)");
  if (c.estimator.bootstrap_max_steps < 1)
    blame({{"tuning", "bootstrap_max_steps"}}, "[tuning] bootstrap_max_steps must be >= 1");
  if (!(c.estimator.bootstrap_tolerance > 0))
    blame({{"tuning", "bootstrap_tolerance"}}, "[tuning] bootstrap_tolerance must be > 0");
  if (c.estimator.instrument_lags < 0)
    blame({{"tuning", "instrument_lags"}}, "[tuning] instrument_lags must be >= 0");
  const auto nz = n * (1 + c.estimator.instrument_lags);
  if (c.estimator.weighting.size() != 0 &&
      (c.estimator.weighting.rows() != nz || c.estimator.weighting.cols() != nz))
    blame({{"tuning", "weighting"}},
          fmt::format("[tuning] weighting must be {} x {} (n_z)", nz, nz));
  // Closed loop with the true plant must be stable, else no task can be run. Cfb is the usual
  // culprit (the plant is the stage's), so the feedback's line is named first.
  const TransferFunction p = true_plant(c);
  const TransferFunction closed = p.feedback(c.feedback);
  if (!closed.is_stable())
    blame({{"feedback", "num"}, {"feedback", "den"}, {"feedback", ""}, {"plant", ""}},
          fmt::format("[feedback] the closed loop P/(1+P Cfb) is unstable (largest pole "
                      "magnitude {:.6f})",
                      closed.max_pole_magnitude()));
  const ReferenceConfig& r = c.reference;
  for (const auto& [key, value] :
       {std::pair{"v_max", r.v_max}, {"a_max", r.a_max}, {"j_max", r.j_max}})
    if (!(value > 0) || !std::isfinite(value))
      blame({{"reference", key}},
            fmt::format("[reference] {} = {} must be finite and > 0", key, value));
  for (const auto& [key, value] : {std::pair{"start_time", r.start_time}, {"dwell", r.dwell}})
    if (!(value >= 0) || !std::isfinite(value))
      blame({{"reference", key}},
            fmt::format("[reference] {} = {} must be finite and >= 0", key, value));
  try {
    reference_signal(c);  // throws if the setpoint does not fit a task
  } catch (const MisconfiguredKey&) {
    throw;
  } catch (const ConfigError& e) {
    blame({{"reference", "moves"}, {"reference", ""}, {"rig", "samples"}},
          std::string("[reference] ") + e.what());
  }
}

}  // namespace ffrig
