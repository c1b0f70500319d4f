#include "ffrig/rig/mimo_rig.hpp"

#include <fmt/format.h>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/mimo_guard.hpp"

namespace ffrig::rig {

std::size_t MimoRig::axis_index(const std::string& axis) const {
  std::string names;
  for (std::size_t a = 0; a < model.axis_names.size(); ++a) {
    if (model.axis_names[a] == axis) return a;
    names += (a ? ", " : "") + model.axis_names[a];
  }
  throw ConfigError(fmt::format("{}: no axis named '{}' (the axes are {})", path, axis, names));
}

MimoAxisSetup MimoRig::axis_setup(std::size_t a) const {
  MimoAxisSetup s;
  s.model = model;
  s.axis = a;
  s.reference = reference;
  return s;
}

// Axis a's one-axis view: what its controller checks and announces, what its task files hold.
// Its row of Cff is one basis of the row's functions, each named as in theta's names
// ("a[x,y]"), over theta_a (its entries' parameters in order).
RigConfig axis_view(const RigConfig& base, const MimoRig& rig, std::size_t a) {
  RigConfig c = base;
  const std::vector<std::string> names = rig.model.cff.names(rig.model.axis_names);
  std::vector<BasisFunction> row;
  Eigen::VectorXd theta(0);
  for (std::size_t e = 0; e < rig.model.cff.entries().size(); ++e) {
    const CffEntry& entry = rig.model.cff.entries()[e];
    if (entry.row != a) continue;
    for (std::size_t i = 0; i < entry.basis.size(); ++i) {
      BasisFunction f = entry.basis[i];  // a rational entry's denominator functions too
      f.name = names[rig.model.cff.offset(e) + i];
      row.push_back(std::move(f));
      theta.conservativeResize(theta.size() + 1);
      theta[theta.size() - 1] =
          rig.theta_init[static_cast<Eigen::Index>(rig.model.cff.offset(e) + i)];
    }
  }
  if (row.empty())
    throw ConfigError(
        fmt::format("{}: axis {} has no entry of Cff in its row (no feedforward to "
                    "tune for its drive)",
                    rig.path, rig.name(a)));
  c.basis = Basis(std::move(row));
  c.theta_init = theta;
  c.theta0 = theta;  // only its size matters here: the plant process has the true stage
  // A rational entry's denominator functions stand in the view's basis as plain functions, so
  // 1 / (Psi theta) is no stage at all: the view's checks of the loop (validate) take the true
  // stage's own entry P_aa instead.
  bool rational_row = false;
  for (const CffEntry& entry : rig.model.cff.entries())
    rational_row = rational_row || (entry.row == a && entry.basis.rational());
  if (rational_row) {
    c.plant_form = PlantForm::kCustom;
    c.custom_plant = rig.model.true_plant->at(a * rig.model.axes() + a);
  }
  c.feedback = rig.model.feedback[a * rig.model.axes() + a];
  c.noise.lambda = rig.noise.lambda.at(a);
  c.samples = rig.samples;
  c.tasks = rig.tasks;
  c.seed = rig.seed;
  c.estimator = rig.estimator;
  return c;
}

bool is_multi_axis_config(const std::string& path, const std::vector<std::string>& overrides) {
  const LoadedConfig c = load_config(path, overrides);
  return c.rig.mimo && c.rig.mimo->size() > 1;
}

MimoRig load_mimo_rig(const std::string& path, const std::vector<std::string>& overrides) {
  const LoadedConfig base = load_config(path, overrides);
  if (!base.rig.mimo || base.rig.mimo->size() < 2)
    throw ConfigError(
        fmt::format("{}: not a multi-axis stage (it needs [[axes]] of 2 or more)", path));
  const MimoConfig& m = *base.rig.mimo;
  MimoRig rig;
  rig.path = path;
  rig.process = base.process;
  rig.model = mimo_loop_model(m);
  rig.extended_plant = mimo_extended_plant(m);
  rig.noise = mimo_noise(base.rig);
  rig.reference = mimo_reference_signals(base.rig);
  rig.theta_init = mimo_theta_init(m);
  rig.estimator = mimo_estimator_config(base.rig);
  rig.seed = base.rig.seed;
  rig.tasks = base.rig.tasks;
  rig.samples = base.rig.samples;
  const UpdateLimits limits = mimo_limits(m, base.rig.limits);
  for (std::size_t a = 0; a < m.size(); ++a) {
    LoadedConfig axis;
    axis.path = path;
    axis.process = base.process;
    axis.rig = axis_view(base.rig, rig, a);
    // The engine's guard on this axis's parameters (check_mimo_update decides on these limits).
    axis.rig.limits = select_limits(limits, axis_parameters(rig.model.cff, a));
    axis.rig.reference = m.axes[a].reference;
    axis.rig.mimo.reset();
    rig.axes.push_back(std::move(axis));
  }
  return rig;
}

}  // namespace ffrig::rig
