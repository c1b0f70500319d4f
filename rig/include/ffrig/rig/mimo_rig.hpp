// A multi-axis config as the rig's processes take it (issue 26, docs/_incoming/mimorig.md): the
// stage (Cfb, the structure of Cff, the true P, the noise, every axis's reference, theta^0 and
// the estimator: what ffrig-session runs) and, per axis, the one-axis view its controller,
// logger and task files use (N, Ts, its reference, Cfb_aa, its row of Cff as one basis, its row
// of theta^0; the process sections shared). Each axis talks on a bus of its own
// (axis_bus_url): the rig's channels unchanged, one set per axis.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/mimo_loop_types.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/rig/mimo_axis.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

struct MimoRig {
  std::string path;
  ProcessSettings process;
  MimoLoopModel model;  ///< with the true stage (model.true_plant)
  /// The true stage in long double for a rational entry's exact form (mimo_extended_plant),
  /// else empty: the plant process runs what the in-process engine runs.
  ExtendedStage extended_plant;
  MimoNoise noise;
  std::vector<std::vector<double>> reference;  ///< [axis][k]
  Eigen::VectorXd theta_init;                  ///< stacked (mimo_stage.hpp's order)
  EstimatorConfig estimator;
  std::uint64_t seed = 1;
  std::int64_t tasks = 0;
  std::size_t samples = 0;
  std::vector<LoadedConfig> axes;  ///< per axis: its one-axis view and the process sections

  std::size_t size() const { return axes.size(); }
  const std::string& name(std::size_t a) const { return model.axis_names.at(a); }
  /// The index of the axis named `name`. @throws ConfigError naming the axes there are.
  std::size_t axis_index(const std::string& name) const;
  /// What axis `a`'s controller runs (row a of the loop).
  MimoAxisSetup axis_setup(std::size_t a) const;
};

/// True if the file at `path` (with `--set` overrides) describes a stage of two or more axes
/// ([[axes]]); a one-axis [[axes]] file is today's one-axis rig (load_config).
bool is_multi_axis_config(const std::string& path, const std::vector<std::string>& overrides);
/// The multi-axis config at `path` (with `--set` overrides). @throws ConfigError (naming the
/// key and the file) for a config the rig cannot run: what the loader refuses, and a coupling
/// entry of Cfb (each axis's controller closes its own loop).
MimoRig load_mimo_rig(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace ffrig::rig
