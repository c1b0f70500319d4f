// The "true unknown system" P with its disturbance v = H eps, stepped sample by sample:
// given u(k) it answers y(k). The same object runs in the in-process engine and in ffrig-plant.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/random.hpp"
#include "ffrig/transfer_function.hpp"

namespace ffrig {

/// How the disturbance enters the output.
enum class NoiseModel {
  kNone,                ///< v = 0
  kInverseSensitivity,  ///< v = H eps with H = 1 + P Cfb (S H = 1), realised in its stable form
  kWhite,               ///< v = eps
  kColoured,            ///< v = H eps with a given stable, monic H
};

struct NoiseConfig {
  NoiseModel model = NoiseModel::kInverseSensitivity;
  double lambda = 2.5e-8;  ///< [m] standard deviation of eps
  TransferFunction h;      ///< H for kColoured
};

/// P = 1 / (Psi theta0): the plant for which theta0 is exactly in the model set; for a rational
/// basis P = A(theta0) / B(theta0).
/// @throws ConfigError if Psi theta0 (B(theta0)) has a zero leading coefficient.
TransferFunction exact_plant(const Basis& basis, const Eigen::VectorXd& theta0);
/// The paper's printed, rounded coefficients (Sect. VI). Not the default: its A(1) = 1e-4 and two
/// of its poles lie just outside the unit circle.
TransferFunction paper_rounded_plant();
/// The paper's feedback controller Cfb (Sect. VI).
TransferFunction paper_feedback_controller();

/// P split as rest / (1 - q^-1)^integrators: roots of the denominator at z = 1 (up to rounding
/// of its coefficients) are taken out and realised with exact coefficients. A rigid-body plant
/// such as 1/(Psi theta0) has a double pole at z = 1 that double-rounded coefficients would
/// split by ~1e-8; the split would leave theta0 just outside the model set.
struct PlantRealization {
  TransferFunction rest;
  int integrators = 0;
};
PlantRealization realize_with_integrators(const TransferFunction& plant);

/// Divides (1 - q^-1) out of the polynomial `coefficients` in place as long as its coefficients
/// sum to 0 up to rounding (1e-12 of their magnitudes), dropping each remainder, and returns how
/// many times. realize_with_integrators' rule, and the rational controller's (controller.hpp).
/// Shrinks the vector; never allocates.
int divide_out_differences(std::vector<double>& coefficients);
int divide_out_differences(std::vector<long double>& coefficients);

/// P = num / den in q^-1 with long double coefficients: a rational stage's exact plant
/// A(theta0) / B(theta0) summed from the basis functions in long double. With B's and A's
/// coefficients rounded to double, P is not exactly in the model set: its resonance and
/// anti-resonance lie next to z = 1, where that rounding moves the stage by ~1e-13 relative,
/// and the weakly excited damping parameters turn that into ~5e-8 of theta (docs/rational.md,
/// "How exact").
struct ExtendedPlant {
  std::vector<long double> num, den;
};
/// The exact plant of a rational basis in long double. @throws ConfigError as exact_plant.
ExtendedPlant exact_plant_extended(const Basis& basis, const Eigen::VectorXd& theta0);

/// y = (b / a) x from rest, direct form II transposed, coefficients and arithmetic in long
/// double. Sized in the constructor: step() and reset() never allocate.
class ExtendedRecursion {
 public:
  ExtendedRecursion() = default;
  /// @throws ConfigError if a is empty or a[0] == 0
  ExtendedRecursion(std::vector<long double> b, std::vector<long double> a);
  long double step(long double x) {
    const std::size_t n = state_.size();
    const long double y = b_[0] * x + (n ? state_[0] : 0.0L);
    for (std::size_t i = 0; i + 1 < n; ++i)
      state_[i] = b_[i + 1] * x - a_[i + 1] * y + state_[i + 1];
    if (n) state_[n - 1] = b_[n] * x - a_[n] * y;
    return y;
  }
  void reset() { std::fill(state_.begin(), state_.end(), 0.0L); }

 private:
  std::vector<long double> b_{0.0L}, a_{1.0L}, state_;
};

class PlantEmulator {
 public:
  /// @param plant the true system P (causal)
  /// @param feedback Cfb, needed for the stable realisation of S H = 1
  /// @param session_seed with the realization and task id, fixes every noise sample
  /// @param extended when given, P realised from it (rest and integrators in long double, y
  ///        rounded once) instead of from `plant`'s double coefficients (extended_plant,
  ///        rig_config.hpp)
  /// @throws ConfigError / UnstableFilterError for a noise model that cannot be realised
  PlantEmulator(const TransferFunction& plant, const NoiseConfig& noise,
                const TransferFunction& feedback, std::uint64_t session_seed,
                const std::optional<ExtendedPlant>& extended = std::nullopt);

  /// Rest state and the noise stream of (session seed, realization, task).
  void begin_task(std::uint64_t task, std::uint64_t realization = 0);
  /// y(k) for the input u(k). Allocation-free.
  double respond(double u) {
    double eps = 0.0;
    if (noise_model_ != NoiseModel::kNone) eps = lambda_ * gauss_.next();
    last_eps_ = eps;
    switch (noise_model_) {
      case NoiseModel::kNone:
        return plant(u);
      case NoiseModel::kInverseSensitivity:
        // v = (1 + P Cfb) eps, added to P u, equals P (u + Cfb eps) + eps: the plant's
        // integrators see Cfb eps instead of integrating eps directly, so nothing drifts.
        return plant(u + noise_path_.step(eps)) + eps;
      case NoiseModel::kWhite:
        return plant(u) + eps;
      case NoiseModel::kColoured:
        return plant(u) + noise_path_.step(eps);
    }
    return 0.0;
  }
  /// eps(k) of the last respond() call [m].
  double last_eps() const { return last_eps_; }

 private:
  double plant(double u) {
    if (extended_) return static_cast<double>(extended_integrators_.step(extended_rest_.step(u)));
    return integrators_.step(plant_rest_.step(u));
  }

  Filter plant_rest_;
  Filter integrators_;
  ExtendedRecursion extended_rest_;  // P from an ExtendedPlant
  ExtendedRecursion extended_integrators_;
  bool extended_;
  Filter noise_path_;
  NoiseModel noise_model_;
  double lambda_;
  std::uint64_t session_seed_;
  GaussianSource gauss_;
  double last_eps_ = 0.0;
};

}  // namespace ffrig
