// Conversions between the rig's LCM messages and the core's values. Doubles are copied as they
// are: LCM sends IEEE doubles bit for bit, so the processes compute what the in-process engine
// computes.
#pragma once

#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ffrig/estimator.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::rig {

Eigen::VectorXd to_vector(const std::vector<double>& v);
std::vector<double> to_std(const Eigen::VectorXd& v);

/// The reference's settings as one line of text (task_start_t.reference).
std::string reference_text(const ReferenceConfig& reference);
/// FNV-1a 64 of the IEEE bytes of r(0..N-1), as the signed field of task_start_t.
std::int64_t reference_fingerprint(const std::vector<double>& r);

/// The task start the controller announces (everything but utime and theta_latency_us).
ffrig_lcm::task_start_t make_task_start(const RigConfig& config, const char* clock_mode,
                                        std::int64_t task, const Eigen::VectorXd& theta,
                                        const std::vector<double>& reference);
/// "" if the task ran with `basis`, else what differs.
std::string basis_mismatch(const ffrig_lcm::task_start_t& start, const Basis& basis);

ffrig_lcm::theta_update_t to_message(const Update& update, const std::string& source);
/// FFRIG_TUNER_REFUSAL of `task` (stamped now): no theta comes for it, and why.
ffrig_lcm::tuner_refusal_t refusal_message(std::int64_t task, const std::string& source,
                                           const std::string& reason);

/// The tuner's JSON of one update: task, method, theta_prev, theta_next, delta, std, ci95,
/// cond, samples (and more diagnostics). Doubles print in their shortest exact form.
nlohmann::json update_json(const Update& update, const std::vector<std::string>& names,
                           const std::string& source);

/// "[22.0000001, 3.00000002e-05]" for messages; %.17g so that it is exact.
std::string format_theta(const Eigen::VectorXd& theta);

}  // namespace ffrig::rig
