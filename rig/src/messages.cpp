#include "ffrig/rig/messages.hpp"

#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/fnv1a.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace ffrig::rig {

Eigen::VectorXd to_vector(const std::vector<double>& v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<Eigen::Index>(i)] = v[i];
  return out;
}

std::vector<double> to_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

std::string reference_text(const ReferenceConfig& r) {
  return fmt::format(
      "third-order setpoint: start_time={} s, dwell={} s, moves=[{}] m, initial_position={} m, "
      "v_max={} m/s, a_max={} m/s^2, j_max={} m/s^3",
      r.start_time, r.dwell, fmt::join(r.moves, ", "), r.initial_position, r.v_max, r.a_max,
      r.j_max);
}

std::int64_t reference_fingerprint(const std::vector<double>& r) {
  return static_cast<std::int64_t>(fnv1a64(r.data(), r.size() * sizeof(double)));
}

ffrig_lcm::task_start_t make_task_start(const RigConfig& config, const char* clock_mode,
                                        std::int64_t task, const Eigen::VectorXd& theta,
                                        const std::vector<double>& reference) {
  ffrig_lcm::task_start_t m{};
  m.utime = 0;
  m.task = task;
  m.samples = static_cast<std::int64_t>(reference.size());
  m.Ts = config.Ts;
  m.clock_mode = clock_mode;
  m.method = method_name(config.estimator.method);
  m.seed = static_cast<std::int64_t>(config.seed);
  m.n_theta = static_cast<int32_t>(theta.size());
  m.theta_names = config.basis.names();
  m.theta = to_std(theta);
  m.basis_length = static_cast<int32_t>(config.basis.max_length());
  // Every parameter's function, numerator psi_i then denominator phi_j (basis_mismatch reads
  // them back by parameter index).
  for (std::size_t i = 0; i < config.basis.size(); ++i) {
    std::vector<double> c = config.basis[i].psi.coefficients();
    c.resize(static_cast<std::size_t>(m.basis_length), 0.0);
    m.basis.push_back(std::move(c));
  }
  m.reference = reference_text(config.reference);
  m.reference_fnv = reference_fingerprint(reference);
  m.theta_latency_us = -1;
  return m;
}

std::string basis_mismatch(const ffrig_lcm::task_start_t& start, const Basis& basis) {
  if (static_cast<std::size_t>(start.n_theta) != basis.size())
    return fmt::format("the task ran with {} basis functions, this config has {}", start.n_theta,
                       basis.size());
  for (std::size_t i = 0; i < basis.size(); ++i) {
    if (start.theta_names[i] != basis[i].name)
      return fmt::format("basis function {} is '{}' in the task, '{}' in this config", i,
                         start.theta_names[i], basis[i].name);
    std::vector<double> c = basis[i].psi.coefficients();
    c.resize(static_cast<std::size_t>(start.basis_length), 0.0);
    if (c != start.basis[i])
      return fmt::format("psi_{} has coefficients [{}] in the task, [{}] in this config",
                         basis[i].name, fmt::join(start.basis[i], ", "), fmt::join(c, ", "));
  }
  return "";
}

ffrig_lcm::tuner_refusal_t refusal_message(std::int64_t task, const std::string& source,
                                           const std::string& reason) {
  ffrig_lcm::tuner_refusal_t r{};
  r.utime = utime_now();
  r.task = task;
  r.source = source;
  r.reason = reason;
  return r;
}

ffrig_lcm::theta_update_t to_message(const Update& u, const std::string& source) {
  ffrig_lcm::theta_update_t m{};
  m.utime = 0;
  m.task = u.task;
  m.second_task = u.second_task;
  m.method = method_name(u.method);
  m.source = source;
  const auto n = static_cast<std::size_t>(u.theta_next.size());
  m.n_theta = static_cast<int32_t>(n);
  m.theta_prev = to_std(u.theta_prev);
  m.theta_next = to_std(u.theta_next);
  m.delta = to_std(u.delta);
  m.covariance.assign(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      m.covariance[i][j] = u.covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
  m.std = to_std(u.std);
  m.ci95_low = to_std(u.ci95_low);
  m.ci95_high = to_std(u.ci95_high);
  m.condition_number = u.condition_number;
  m.residual_rms = u.residual_rms;
  m.samples = u.samples;
  m.bootstrap_steps = u.bootstrap_steps;
  m.bootstrap_converged = u.bootstrap_converged ? 1 : 0;
  m.n_warnings = static_cast<int32_t>(u.warnings.size());
  m.warnings = u.warnings;
  return m;
}

nlohmann::json update_json(const Update& u, const std::vector<std::string>& names,
                           const std::string& source) {
  nlohmann::json ci = nlohmann::json::array();
  for (Eigen::Index i = 0; i < u.theta_next.size(); ++i)
    ci.push_back({u.ci95_low[i], u.ci95_high[i]});
  nlohmann::json j;
  j["task"] = u.task;
  if (u.second_task >= 0) j["second_task"] = u.second_task;
  j["method"] = method_name(u.method);
  j["names"] = names;
  j["theta_prev"] = to_std(u.theta_prev);
  j["theta_next"] = to_std(u.theta_next);
  j["delta"] = to_std(u.delta);
  j["std"] = to_std(u.std);
  j["ci95"] = ci;
  j["cond"] = u.condition_number;
  j["samples"] = u.samples;
  j["residual_rms"] = u.residual_rms;
  j["bootstrap_steps"] = u.bootstrap_steps;
  j["bootstrap_converged"] = u.bootstrap_converged;
  j["warnings"] = u.warnings;
  j["source"] = source;
  return j;
}

std::string format_theta(const Eigen::VectorXd& theta) {
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < theta.size(); ++i) parts.push_back(fmt::format("{:.17g}", theta[i]));
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

}  // namespace ffrig::rig
