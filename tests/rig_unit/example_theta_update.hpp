// A tuner's theta update as the tests send it: two parameters, from the paper's theta_init, with
// an interval and a covariance (for the controller's parts, the view and the authentication).
#pragma once

#include <ffrig_lcm/theta_update_t.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ffrig::rig::test {

/// A theta update from `task` (theta_prev: the paper's theta_init [16, 1e-5]) to `next`.
inline ffrig_lcm::theta_update_t theta_update(std::int64_t task, const std::vector<double>& next,
                                              const std::string& method = "prop") {
  const std::vector<double> init{16.0, 1e-5};
  ffrig_lcm::theta_update_t u{};
  u.task = task;
  u.second_task = -1;
  u.method = method;
  u.n_theta = 2;
  u.theta_prev = init;
  u.theta_next = next;
  u.ci95_low = u.ci95_high = next;
  for (std::size_t i = 0; i < 2; ++i) u.delta.push_back(next[i] - init[i]);
  u.covariance = {{1e-2, 0.0}, {0.0, 1e-14}};
  u.std = {0.1, 1e-7};
  return u;
}

}  // namespace ffrig::rig::test
