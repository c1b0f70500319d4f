// A multi-axis stage in the rig's config (issue 26): the [[axes]], [[feedforward]] and
// [[plant.entries]] of the file, as plain values, and the core structures they make
// (CffStructure, the stage P, Cfb, MimoNoise, the references, the stacked limits). A file
// without [[axes]] is a one-axis config as before (RigConfig::mimo empty). This header does no
// I/O; the reader is config/src/mimo_config_file.cpp, called by the rig's one loader
// (config_file.hpp), so every program that reads the file sees the same stage.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/mimo_stage.hpp"
#include "ffrig/reference.hpp"
#include "ffrig/transfer_function.hpp"
#include "ffrig/update_limits.hpp"

namespace ffrig {

struct RigConfig;

/// The most axes a stage may have (CffStructure's cofactor expansion is n!).
inline constexpr std::size_t kMaxAxes = 8;

/// One [[axes]] table: an axis's drive u_a, encoder y_a and its own loop.
struct AxisConfig {
  std::string name;
  TransferFunction feedback;  ///< Cfb_aa (default: [feedback])
  double lambda = 0.0;        ///< [m] its noise level (default: [noise] lambda)
  ReferenceConfig reference;  ///< its moves (each key's default: [reference]'s)
};

/// One [[feedforward]] table: the entry Cff_(drive, reference) = sum_i psi_i theta_i.
struct FeedforwardConfig {
  std::size_t drive = 0;      ///< the axis whose u it feeds (row)
  std::size_t reference = 0;  ///< the axis whose r it reads (column)
  Basis basis;
  Eigen::VectorXd theta0;      ///< the true parameters (form = "exact" builds P from them)
  Eigen::VectorXd theta_init;  ///< theta^0 of a session
  /// Its bounds, signs and step floors (each empty: none), stacked by mimo_limits.
  Eigen::VectorXd lower, upper, min_step;
  std::vector<SignConstraint> sign;
  bool coupling() const { return drive != reference; }
};

/// One [[plant.entries]] table: P_(output, input) for form = "custom".
struct PlantEntryConfig {
  std::size_t output = 0;  ///< the encoder y it reaches (row)
  std::size_t input = 0;   ///< the drive u it comes from (column)
  TransferFunction tf;
};

struct MimoConfig {
  std::vector<AxisConfig> axes;
  /// Every [[feedforward]] entry in the file's order; the tuned Cff is these, without the
  /// coupling entries when `coupling` is false.
  std::vector<FeedforwardConfig> feedforward;
  bool custom_plant = false;  ///< [plant] form = "custom": P from `plant`, else Cff(theta0)^-1
  std::vector<PlantEntryConfig> plant;
  /// [tuning] coupling: false drops Cff's coupling entries from the tuning (the stage keeps its
  /// coupling): the cross-talk the diagonal alone leaves.
  bool coupling = true;
  std::size_t size() const { return axes.size(); }
  std::vector<std::string> axis_names() const;
  /// The entries tuned (all, or the diagonal ones when coupling is off), as indices into
  /// `feedforward`.
  std::vector<std::size_t> tuned_entries() const;
};

/// The tuned Cff's structure (an entry may be rational).
CffStructure mimo_cff(const MimoConfig& m);
/// theta0 / theta_init of the tuned entries, stacked in CffStructure's order.
Eigen::VectorXd mimo_theta0(const MimoConfig& m);
Eigen::VectorXd mimo_theta_init(const MimoConfig& m);
/// The tuned entries' limits stacked into one UpdateLimits (an entry without a bound gets
/// -inf / +inf, without a floor 0, without a sign any); max_relative_step and interval_steps
/// from [limits] (`shared`).
UpdateLimits mimo_limits(const MimoConfig& m, const UpdateLimits& shared);
/// The true stage P, n x n row-major: [[plant.entries]] (absent entries 0) or, form = "exact",
/// Cff(theta0)^-1 of every [[feedforward]] entry (the coupling ones too, whatever `coupling`).
std::vector<TransferFunction> mimo_true_plant(const MimoConfig& m);
/// The exact stage in long double (exact_stage_extended) for form = "exact" with a rational
/// entry, for MimoPlant; else empty (P's double coefficients are the stage).
ExtendedStage mimo_extended_plant(const MimoConfig& m);
/// Cfb (diagonal, each axis's own), the tuned Cff's structure, the true stage, the axes' names.
MimoLoopModel mimo_loop_model(const MimoConfig& m);
/// [noise] model and h with each axis's lambda.
MimoNoise mimo_noise(const RigConfig& config);
/// r_a(k) of every axis, N samples at Ts. @throws ConfigError naming the axis if its setpoint
/// does not fit a task.
std::vector<std::vector<double>> mimo_reference_signals(const RigConfig& config);
/// The estimator settings for the stage: [tuning]'s, with the residual level check at the
/// axis's lambda for one axis (the SISO estimator runs there).
EstimatorConfig mimo_estimator_config(const RigConfig& config);

/// A one-axis [[axes]] config as the one-axis RigConfig it is (basis, theta0, theta_init,
/// limits, Cfb, lambda, reference and plant of the axis; RigConfig::mimo empty): the SISO
/// engine runs it, so that it gives the SISO numbers bit for bit (and takes a rational entry).
/// @throws ConfigError unless the config has exactly one axis.
RigConfig single_axis_config(const RigConfig& config);

/// @throws ConfigError "<program> does not take a multi-axis config ([[axes]]) yet" if it has
/// [[axes]]: for the programs that run one axis only.
void require_one_axis(const RigConfig& config, const std::string& program);

}  // namespace ffrig
