#include "ffrig/feedforward_guard.hpp"

#include <fmt/format.h>

#include "ffrig/errors.hpp"
#include "ffrig/instruments.hpp"

namespace ffrig {

std::string unstable_feedforward(const Basis& basis, const Eigen::VectorXd& theta) {
  if (!basis.rational() || static_cast<std::size_t>(theta.size()) != basis.size()) return "";
  const Polynomial a = basis.denominator_polynomial(theta);
  if (schur_cohn_stable(a)) return "";
  const double pole = TransferFunction(Polynomial({1.0}), a).max_pole_magnitude();
  return fmt::format(
      "Cff(theta) = B/A is unstable: A(theta) has a root of magnitude {:.6f} (>= 1), so the "
      "feedforward would diverge; theta is not applied. Check that the denominator entries "
      "describe the stage's anti-resonance (a lightly damped one needs a task whose reference "
      "excites it), or lower [limits] max_relative_step so that a step cannot jump that far",
      pole);
}

std::string refused_feedforward(const Basis& basis, const TransferFunction& feedback,
                                const Eigen::VectorXd& theta) {
  if (std::string a = unstable_feedforward(basis, theta); !a.empty()) return a;
  if (!basis.rational() || static_cast<std::size_t>(theta.size()) != basis.size()) return "";
  try {
    inverse_loop_filter(LoopModel{feedback, basis, std::nullopt}, theta);
  } catch (const Error& e) {
    // inverse_loop_filter's words (the pole, what the estimators cannot do there, what to do).
    return fmt::format(
        "theta is not applied: no update could be computed from a task run with it: {}", e.what());
  }
  return "";
}

}  // namespace ffrig
