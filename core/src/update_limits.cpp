#include "ffrig/update_limits.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "ffrig/enum_names.hpp"
#include "ffrig/errors.hpp"

namespace ffrig {
namespace {

std::string param_name(const std::vector<std::string>& names, Eigen::Index i) {
  return static_cast<std::size_t>(i) < names.size() ? "theta_" + names[static_cast<std::size_t>(i)]
                                                    : fmt::format("theta[{}]", i);
}

// {:.9g} prints -0 as "-0": the reason then shows why it was refused. NaN's sign bit means
// nothing (TOML's nan may come with it set): always "nan".
std::string number(double v) { return std::isnan(v) ? "nan" : fmt::format("{:.9g}", v); }

// The 95 % half-width in std: the quantile the update's interval is made with (estimator.cpp).
constexpr double kHalfWidth95 = 1.959963984540054;

constexpr EnumName<SignConstraint> kSignNames[] = {{SignConstraint::kAny, "any"},
                                                   {SignConstraint::kPositive, "positive"},
                                                   {SignConstraint::kNegative, "negative"}};

}  // namespace

const char* sign_name(SignConstraint s) { return name_in(kSignNames, s, "any"); }

SignConstraint parse_sign(const std::string& name) { return parse_in(kSignNames, name, "sign"); }

std::string outside_limits(const UpdateLimits& limits, const Eigen::VectorXd& theta,
                           const std::vector<std::string>& names) {
  const Eigen::Index n = theta.size();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = theta[i];
    const std::string name = param_name(names, i);
    if (!std::isfinite(v)) return fmt::format("{} = {} is not finite", name, number(v));
    // Strict comparisons: -0 == 0, so -0 is no more inside (0, ...) than 0 is.
    if (limits.lower.size() == n && !(v > limits.lower[i]))
      return fmt::format("{} = {} is not above its lower bound {}", name, number(v),
                         number(limits.lower[i]));
    if (limits.upper.size() == n && !(v < limits.upper[i]))
      return fmt::format("{} = {} is not below its upper bound {}", name, number(v),
                         number(limits.upper[i]));
    const auto s = static_cast<std::size_t>(i) < limits.sign.size()
                       ? limits.sign[static_cast<std::size_t>(i)]
                       : SignConstraint::kAny;
    if ((s == SignConstraint::kPositive && !(v > 0.0)) ||
        (s == SignConstraint::kNegative && !(v < 0.0)))
      return fmt::format("{} = {} is not {}", name, number(v), sign_name(s));
  }
  return "";
}

UpdateDecision check_update(const UpdateLimits& limits, const Eigen::VectorXd& current,
                            const Eigen::VectorXd& proposed, const std::vector<std::string>& names,
                            const Eigen::VectorXd& std) {
  if (proposed.size() != current.size())
    return {false,
            fmt::format("theta has {} entries, expected {}", proposed.size(), current.size())};
  if (std::string why = outside_limits(limits, proposed, names); !why.empty()) return {false, why};
  for (Eigen::Index i = 0; i < proposed.size(); ++i) {
    const double floor = limits.min_step.size() == proposed.size() ? limits.min_step[i] : 0.0;
    // The interval's floor only where the update says how sure it is (a NaN std floors nothing).
    const double half = std.size() == proposed.size() && std::isfinite(std[i]) && std[i] >= 0.0
                            ? kHalfWidth95 * std[i]
                            : 0.0;
    const double data_floor = limits.interval_steps * half;
    const double allowed =
        std::max({limits.max_relative_step * std::abs(current[i]), floor, data_floor});
    const double step = std::abs(proposed[i] - current[i]);
    if (!(step <= allowed)) {
      // At 0 the relative limit is 0: say which key lets such a parameter move (a user whose
      // basis starts at 0, e.g. a rational denominator, otherwise sees it refused every task).
      const std::string at_zero =
          current[i] == 0.0
              ? fmt::format(
                    "; to let it leave 0 by more on one update, raise [limits] min_step[{}]", i)
              : std::string();
      return {false,
              fmt::format("{} would move by {} from {} (limit {}: max_relative_step {} x |theta|, "
                          "at least min_step {} and interval_steps {} x the update's 95% "
                          "half-width {}){}",
                          param_name(names, i), number(step), number(current[i]), number(allowed),
                          number(limits.max_relative_step), number(floor),
                          number(limits.interval_steps), number(half), at_zero)};
    }
  }
  return {true, ""};
}

void canonicalize_zeros(Eigen::VectorXd& theta) {
  theta.array() += 0.0;  // -0 + 0 = +0 in round-to-nearest; every other value is unchanged
}

std::string limits_problem(const UpdateLimits& l, Eigen::Index n) {
  auto sized = [&](const char* key, Eigen::Index size) {
    return size != 0 && size != n
               ? fmt::format("[limits] {} has {} entries, the basis {}", key, size, n)
               : std::string();
  };
  for (const auto& s : {sized("lower", l.lower.size()), sized("upper", l.upper.size()),
                        sized("min_step", l.min_step.size()),
                        sized("sign", static_cast<Eigen::Index>(l.sign.size()))})
    if (!s.empty()) return s;
  for (Eigen::Index i = 0; i < l.lower.size(); ++i)
    if (std::isnan(l.lower[i])) return fmt::format("[limits] lower[{}] is NaN", i);
  for (Eigen::Index i = 0; i < l.upper.size(); ++i)
    if (std::isnan(l.upper[i])) return fmt::format("[limits] upper[{}] is NaN", i);
  if (l.lower.size() == n && l.upper.size() == n)
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(l.lower[i] < l.upper[i]))
        return fmt::format("[limits] lower[{}] = {} is not below upper[{}] = {}", i,
                           number(l.lower[i]), i, number(l.upper[i]));
  if (!(l.max_relative_step > 0) || !std::isfinite(l.max_relative_step))
    return fmt::format("[limits] max_relative_step = {} must be finite and > 0",
                       number(l.max_relative_step));
  if (!(l.interval_steps >= 0) || !std::isfinite(l.interval_steps))
    return fmt::format("[limits] interval_steps = {} must be finite and >= 0",
                       number(l.interval_steps));
  for (Eigen::Index i = 0; i < l.min_step.size(); ++i)
    if (!(l.min_step[i] >= 0) || !std::isfinite(l.min_step[i]))
      return fmt::format("[limits] min_step[{}] = {} must be finite and >= 0", i,
                         number(l.min_step[i]));
  return "";
}

}  // namespace ffrig
