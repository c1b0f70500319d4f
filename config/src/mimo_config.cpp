// The core structures of a multi-axis config (mimo_config.hpp): Cff's structure, the stacked
// theta and limits, the stage, Cfb, the noise, the references, and a one-axis config as the
// RigConfig it is.
#include "ffrig/mimo_config.hpp"

#include <fmt/format.h>

#include <limits>

#include "ffrig/errors.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

std::vector<CffEntry> cff_entries(const MimoConfig& m, const std::vector<std::size_t>& which) {
  std::vector<CffEntry> out;
  for (std::size_t e : which) {
    const FeedforwardConfig& f = m.feedforward[e];
    out.push_back({f.drive, f.reference, f.basis});
  }
  return out;
}

std::vector<std::size_t> all_entries(const MimoConfig& m) {
  std::vector<std::size_t> all(m.feedforward.size());
  for (std::size_t e = 0; e < all.size(); ++e) all[e] = e;
  return all;
}

// The entries' vectors stacked; an entry without one gets `fill`.
Eigen::VectorXd stacked(const MimoConfig& m, const std::vector<std::size_t>& which,
                        Eigen::VectorXd FeedforwardConfig::*member, double fill) {
  Eigen::Index n = 0;
  for (std::size_t e : which) n += static_cast<Eigen::Index>(m.feedforward[e].basis.size());
  Eigen::VectorXd out(n);
  Eigen::Index at = 0;
  for (std::size_t e : which) {
    const FeedforwardConfig& f = m.feedforward[e];
    const auto k = static_cast<Eigen::Index>(f.basis.size());
    const Eigen::VectorXd& v = f.*member;
    if (v.size() == k)
      out.segment(at, k) = v;
    else
      out.segment(at, k).setConstant(fill);
    at += k;
  }
  return out;
}

bool any_given(const MimoConfig& m, const std::vector<std::size_t>& which,
               Eigen::VectorXd FeedforwardConfig::*member) {
  for (std::size_t e : which)
    if ((m.feedforward[e].*member).size() != 0) return true;
  return false;
}

}  // namespace

std::vector<std::string> MimoConfig::axis_names() const {
  std::vector<std::string> names;
  for (const AxisConfig& a : axes) names.push_back(a.name);
  return names;
}

std::vector<std::size_t> MimoConfig::tuned_entries() const {
  std::vector<std::size_t> out;
  for (std::size_t e = 0; e < feedforward.size(); ++e)
    if (coupling || !feedforward[e].coupling()) out.push_back(e);
  return out;
}

CffStructure mimo_cff(const MimoConfig& m) {
  return CffStructure(m.size(), cff_entries(m, m.tuned_entries()));
}

Eigen::VectorXd mimo_theta0(const MimoConfig& m) {
  const std::vector<std::size_t> which = m.tuned_entries();
  if (!any_given(m, which, &FeedforwardConfig::theta0)) return Eigen::VectorXd();
  return stacked(m, which, &FeedforwardConfig::theta0, std::numeric_limits<double>::quiet_NaN());
}

Eigen::VectorXd mimo_theta_init(const MimoConfig& m) {
  return stacked(m, m.tuned_entries(), &FeedforwardConfig::theta_init, 0.0);
}

UpdateLimits mimo_limits(const MimoConfig& m, const UpdateLimits& shared) {
  const std::vector<std::size_t> which = m.tuned_entries();
  const double inf = std::numeric_limits<double>::infinity();
  UpdateLimits out;
  out.max_relative_step = shared.max_relative_step;
  out.interval_steps = shared.interval_steps;
  if (any_given(m, which, &FeedforwardConfig::lower))
    out.lower = stacked(m, which, &FeedforwardConfig::lower, -inf);
  if (any_given(m, which, &FeedforwardConfig::upper))
    out.upper = stacked(m, which, &FeedforwardConfig::upper, inf);
  if (any_given(m, which, &FeedforwardConfig::min_step))
    out.min_step = stacked(m, which, &FeedforwardConfig::min_step, 0.0);
  bool signs = false;
  for (std::size_t e : which) signs = signs || !m.feedforward[e].sign.empty();
  if (signs)
    for (std::size_t e : which) {
      const FeedforwardConfig& f = m.feedforward[e];
      if (f.sign.empty())
        out.sign.insert(out.sign.end(), f.basis.size(), SignConstraint::kAny);
      else
        out.sign.insert(out.sign.end(), f.sign.begin(), f.sign.end());
    }
  return out;
}

std::vector<TransferFunction> mimo_true_plant(const MimoConfig& m) {
  const std::size_t n = m.size();
  if (m.custom_plant) {
    std::vector<TransferFunction> p(n * n, zero_transfer_function());
    for (const PlantEntryConfig& e : m.plant) p[e.output * n + e.input] = e.tf;
    return p;
  }
  // Every entry, the coupling ones too: switching them off in the tuning leaves the stage as
  // it is.
  const std::vector<std::size_t> all = all_entries(m);
  const CffStructure full(n, cff_entries(m, all));
  return exact_stage(full, stacked(m, all, &FeedforwardConfig::theta0, 0.0));
}

ExtendedStage mimo_extended_plant(const MimoConfig& m) {
  if (m.custom_plant) return {};
  const std::vector<std::size_t> all = all_entries(m);
  const CffStructure full(m.size(), cff_entries(m, all));
  if (!full.rational()) return {};
  return exact_stage_extended(full, stacked(m, all, &FeedforwardConfig::theta0, 0.0));
}

MimoLoopModel mimo_loop_model(const MimoConfig& m) {
  MimoLoopModel model;
  std::vector<TransferFunction> feedback;
  for (const AxisConfig& a : m.axes) feedback.push_back(a.feedback);
  model.feedback = diagonal_matrix(feedback);
  model.cff = mimo_cff(m);
  model.true_plant = mimo_true_plant(m);
  model.axis_names = m.axis_names();
  return model;
}

MimoNoise mimo_noise(const RigConfig& config) {
  MimoNoise noise;
  noise.model = config.noise.model;
  noise.h = config.noise.h;
  for (const AxisConfig& a : config.mimo->axes) noise.lambda.push_back(a.lambda);
  return noise;
}

std::vector<std::vector<double>> mimo_reference_signals(const RigConfig& config) {
  std::vector<std::vector<double>> r;
  for (const AxisConfig& a : config.mimo->axes) {
    try {
      r.push_back(sample_reference(ThirdOrderSetpoint(a.reference), config.Ts, config.samples).r);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("[[axes]] '{}': {}", a.name, e.what()));
    }
  }
  return r;
}

EstimatorConfig mimo_estimator_config(const RigConfig& config) {
  EstimatorConfig e = config.estimator;
  if (config.mimo && config.mimo->size() == 1)
    e.diagnostics.expected_noise_rms =
        config.noise.model == NoiseModel::kNone ? 0.0 : config.mimo->axes[0].lambda;
  return e;
}

RigConfig single_axis_config(const RigConfig& config) {
  if (!config.mimo || config.mimo->size() != 1)
    throw ConfigError("single_axis_config: the config does not have exactly one axis");
  const MimoConfig& m = *config.mimo;
  const AxisConfig& axis = m.axes[0];
  RigConfig c = config;
  c.mimo.reset();
  const FeedforwardConfig& f = m.feedforward[0];
  c.basis = f.basis;
  c.theta0 = f.theta0.size() ? f.theta0 : Eigen::VectorXd::Zero(f.theta_init.size());
  c.theta_init = f.theta_init;
  c.limits = mimo_limits(m, config.limits);
  c.feedback = axis.feedback;
  c.noise.lambda = axis.lambda;
  c.reference = axis.reference;
  c.estimator = mimo_estimator_config(config);
  if (m.custom_plant) {
    c.plant_form = PlantForm::kCustom;
    c.custom_plant = m.plant[0].tf;
  } else {
    c.plant_form = PlantForm::kExact;
  }
  return c;
}

void require_one_axis(const RigConfig& config, const std::string& program) {
  if (config.mimo)
    throw ConfigError(fmt::format("{} does not take a multi-axis config ([[axes]], {} axes) yet",
                                  program, config.mimo->size()));
}

}  // namespace ffrig
