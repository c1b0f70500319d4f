// theta as the console prints it (ffrig-status --follow) and ffrig-view's page shows it: one
// format, so that the page and the console show the same digits.
#pragma once

#include <ffrig_lcm/theta_update_t.hpp>

#include <string>
#include <vector>

namespace ffrig::rig {

/// "[21.9999988, 2.99923839e-05]": 9 significant digits each.
std::string theta_text(const std::vector<double>& theta);
/// "[21.9999988 ±7.4e-05, 2.99923839e-05 ±2.8e-08]": theta_next with half its 95 % interval.
std::string theta_interval_text(const ffrig_lcm::theta_update_t& u);

}  // namespace ffrig::rig
