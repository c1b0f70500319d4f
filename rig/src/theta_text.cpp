// theta as the console prints it (theta_text.hpp).
#include "ffrig/rig/theta_text.hpp"

#include <fmt/format.h>

namespace ffrig::rig {

std::string theta_text(const std::vector<double>& theta) {
  std::vector<std::string> parts;
  for (double v : theta) parts.push_back(fmt::format("{:.9g}", v));
  return "[" + fmt::format("{}", fmt::join(parts, ", ")) + "]";
}

std::string theta_interval_text(const ffrig_lcm::theta_update_t& u) {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < u.theta_next.size(); ++i)
    parts.push_back(
        fmt::format("{:.9g} ±{:.2g}", u.theta_next[i], 0.5 * (u.ci95_high[i] - u.ci95_low[i])));
  return "[" + fmt::format("{}", fmt::join(parts, ", ")) + "]";
}

}  // namespace ffrig::rig
