#include "ffrig/feedforward_guard.hpp"

#include <fmt/format.h>

#include "ffrig/transfer_function.hpp"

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

}  // namespace ffrig
