#include "ffrig/update_limits.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ffrig {

UpdateDecision check_update(const UpdateLimits& limits, const Eigen::VectorXd& current,
                            const Eigen::VectorXd& proposed,
                            const std::vector<std::string>& names) {
  auto name = [&](Eigen::Index i) {
    return static_cast<std::size_t>(i) < names.size()
               ? "theta_" + names[static_cast<std::size_t>(i)]
               : fmt::format("theta[{}]", i);
  };
  if (proposed.size() != current.size())
    return {false,
            fmt::format("theta has {} entries, expected {}", proposed.size(), current.size())};
  for (Eigen::Index i = 0; i < proposed.size(); ++i) {
    const double v = proposed[i];
    if (!std::isfinite(v)) return {false, fmt::format("{} = {} is not finite", name(i), v)};
    if (limits.lower.size() == proposed.size() && v < limits.lower[i])
      return {false, fmt::format("{} = {:.9g} is below its lower bound {:.9g}", name(i), v,
                                 limits.lower[i])};
    if (limits.upper.size() == proposed.size() && v > limits.upper[i])
      return {false, fmt::format("{} = {:.9g} is above its upper bound {:.9g}", name(i), v,
                                 limits.upper[i])};
    if (current[i] != 0.0) {
      const double step = std::abs(v - current[i]) / std::abs(current[i]);
      if (step > limits.max_relative_step)
        return {false, fmt::format("{} would move by {:.3g} of its value (limit {:.3g})", name(i),
                                   step, limits.max_relative_step)};
    }
  }
  return {true, ""};
}

}  // namespace ffrig
