#include "ffrig/plant.hpp"

#include <cmath>

#include "extended_delta.hpp"
#include "ffrig/errors.hpp"

namespace ffrig {

TransferFunction exact_plant(const Basis& basis, const Eigen::VectorXd& theta0) {
  if (basis.rational()) {
    // P = Cff(theta0)^-1 = A(theta0) / B(theta0): A's roots are the stage's zeros (the
    // anti-resonance), B's the poles (the rigid body's double pole at z = 1 among them).
    const Polynomial b = basis.numerator_polynomial(theta0);
    if (b[0] == 0.0)
      throw ConfigError(
          "the exact plant A(theta0)/B(theta0) is not causal: B(theta0) starts with 0");
    return TransferFunction(basis.denominator_polynomial(theta0), b);
  }
  const Polynomial a = basis.feedforward(theta0);
  if (a[0] == 0.0)
    throw ConfigError("the exact plant 1/(Psi theta0) is not causal: Psi theta0 starts with 0");
  return TransferFunction(Polynomial({1.0}), a);
}

TransferFunction paper_rounded_plant() {
  return TransferFunction(Polynomial({1.761e-9}), Polynomial({1.0, -3.69, 5.225, -3.38, 0.8451}));
}

TransferFunction paper_feedback_controller() {
  return TransferFunction(Polynomial({0.0, 7.444e4, -1.47e5, 7.259e4}),
                          Polynomial({1.0, -2.736, 2.49, -0.7537}));
}

namespace {
template <typename Real>
int divided_out(std::vector<Real>& a) {
  int m = 0;
  for (;;) {
    Real sum = 0, scale = 0;
    for (Real v : a) {
      sum += v;
      scale += std::abs(v);
    }
    if (a.size() < 2 || std::abs(sum) > 1e-12 * scale) break;
    // Synthetic division by (1 - q^-1): q_i = a_0 + ... + a_i (q_i overwrites a_i after reading
    // it); the remainder A(1) ~ 0 is rounding and is dropped.
    Real acc = 0;
    for (std::size_t i = 0; i + 1 < a.size(); ++i) a[i] = acc += a[i];
    a.pop_back();
    ++m;
  }
  return m;
}
}  // namespace

int divide_out_differences(std::vector<double>& a) { return divided_out(a); }
int divide_out_differences(std::vector<long double>& a) { return divided_out(a); }

ExtendedPlant exact_plant_extended(const Basis& basis, const Eigen::VectorXd& theta0) {
  if (!basis.rational()) throw ConfigError("exact_plant_extended: the basis is not rational");
  exact_plant(basis, theta0);  // its checks
  const internal::DeltaFraction f =
      internal::delta_fraction(basis, internal::delta_functions(basis), theta0);
  return ExtendedPlant{internal::delta_recursion(f.a, f.b)};
}

PlantRealization realize_with_integrators(const TransferFunction& plant) {
  std::vector<double> a = plant.den().trimmed().coefficients();
  const int m = divide_out_differences(a);
  return {TransferFunction(plant.num(), Polynomial(a)), m};
}

namespace {
TransferFunction integrator_filter(int m) {
  Polynomial unit({1.0});
  for (int i = 0; i < m; ++i) unit = unit * Polynomial({1.0, -1.0});
  return TransferFunction(Polynomial({1.0}), unit);
}

TransferFunction noise_path_for(const NoiseConfig& noise, const TransferFunction& feedback) {
  switch (noise.model) {
    case NoiseModel::kInverseSensitivity:
      return feedback;
    case NoiseModel::kColoured:
      if (!noise.h.is_stable())
        throw UnstableFilterError("H (coloured noise model)", noise.h.max_pole_magnitude());
      return noise.h;
    default:
      return TransferFunction();
  }
}
}  // namespace

PlantEmulator::PlantEmulator(const TransferFunction& plant, const NoiseConfig& noise,
                             const TransferFunction& feedback, std::uint64_t session_seed,
                             const std::optional<ExtendedPlant>& extended)
    : plant_rest_(realize_with_integrators(plant).rest),
      integrators_(integrator_filter(realize_with_integrators(plant).integrators)),
      extended_(extended.has_value()),
      noise_path_(noise_path_for(noise, feedback)),
      noise_model_(noise.model),
      lambda_(noise.lambda),
      session_seed_(session_seed) {
  if (!(noise.lambda >= 0.0) || !std::isfinite(noise.lambda))
    throw ConfigError("noise lambda must be a finite number >= 0");
  if (extended_) extended_plant_ = extended->recursion;
  begin_task(0);
}

void PlantEmulator::begin_task(std::uint64_t task, std::uint64_t realization) {
  plant_rest_.reset();
  integrators_.reset();
  extended_plant_.reset();
  noise_path_.reset();
  gauss_.reseed(stream_seed(session_seed_, realization, task));
  last_eps_ = 0.0;
}

}  // namespace ffrig
