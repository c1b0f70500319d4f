// The "true unknown system" P with its disturbance v = H eps, stepped sample by sample:
// given u(k) it answers y(k). The same object runs in the in-process engine and in ffrig-plant.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "ffrig/basis.hpp"
#include "ffrig/delta_recursion.hpp"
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

/// A rational stage's exact plant P = A(theta0) / B(theta0), with B and A summed from the basis
/// functions in long double in the delta operator (the rational regressor's own sums,
/// extended_delta.hpp) and realised there. In q^-1 (B's and A's coefficients summed in long double,
/// B's differences divided out with their remainder dropped) it was not exactly the stage the
/// basis defines: the remainder B(1) of the double psi_i is not 0, and the loop at a theta^j far
/// from theta0 drifted 3.5e-13 m from a quadruple-precision loop, which kept the first
/// noise-free update 4.3e-8 from theta0 (m1 2.1e-5); in delta it is 1e-17 m and 2e-12
/// (docs/rational.md, "How exact").
struct ExtendedPlant {
  DeltaRecursion recursion;
};
/// The exact plant of a rational basis in long double. @throws ConfigError as exact_plant.
ExtendedPlant exact_plant_extended(const Basis& basis, const Eigen::VectorXd& theta0);

class PlantEmulator {
 public:
  /// @param plant the true system P (causal)
  /// @param feedback Cfb, needed for the stable realisation of S H = 1
  /// @param session_seed with the realization and task id, fixes every noise sample
  /// @param extended when given, P realised from it (in delta, long double, y rounded once) instead
  /// of from `plant`'s double coefficients (extended_plant,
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
    if (extended_) return static_cast<double>(extended_plant_.step(u));
    return integrators_.step(plant_rest_.step(u));
  }

  Filter plant_rest_;
  Filter integrators_;
  DeltaRecursion extended_plant_;  // P from an ExtendedPlant
  bool extended_;
  Filter noise_path_;
  NoiseModel noise_model_;
  double lambda_;
  std::uint64_t session_seed_;
  GaussianSource gauss_;
  double last_eps_ = 0.0;
};

}  // namespace ffrig
