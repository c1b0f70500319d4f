#include "ffrig/mimo_session.hpp"

#include <fmt/format.h>

#include "ffrig/error_stats_fast.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_guard.hpp"
#include "stop_verdict.hpp"

namespace ffrig {
namespace {

const RigConfig& validated(const RigConfig& c) {
  if (!c.mimo)
    throw ConfigError(
        "MimoSession: the config has no [[axes]] (a one-axis stage runs in "
        "InProcessSession)");
  validate(c);
  const Method m = c.estimator.method;
  if (c.mimo->size() > 1 &&
      !(m == Method::kLeastSquares || m == Method::kMethod1 || m == Method::kMethod2 ||
        m == Method::kProposed || m == Method::kOptimal))
    throw ConfigError(
        fmt::format("method '{}' is not defined for a multi-axis stage (ls, m1, "
                    "m2, prop, opt are)",
                    method_name(m)));
  return c;
}

}  // namespace

bool MimoTaskOutcome::applied() const {
  if (decisions.empty()) return false;
  for (const UpdateDecision& d : decisions)
    if (!d.accepted) return false;
  return true;
}

MimoSession::MimoSession(const RigConfig& config, std::uint64_t realization)
    : config_(validated(config)),
      model_(mimo_loop_model(*config_.mimo)),
      estimator_(mimo_estimator_config(config_)),
      limits_(mimo_limits(*config_.mimo, config_.limits)),
      names_(model_.cff.names(model_.axis_names)),
      theta0_(mimo_theta0(*config_.mimo)),
      realization_(realization),
      loop_(*model_.true_plant, model_, mimo_noise(config_), mimo_reference_signals(config_),
            config_.seed, mimo_extended_plant(*config_.mimo)),
      scheduler_(config_.estimator.method),
      theta_(mimo_theta_init(*config_.mimo)) {}

MimoTaskOutcome MimoSession::run_next_task() {
  MimoTaskOutcome out;
  const int previous = last_;
  last_ = tasks_per_update(config_.estimator.method) == 2 ? 1 - last_ : 0;
  out.task = next_task_++;
  out.theta = theta_;
  MimoTaskData& data = tasks_[last_];
  loop_.run_task(theta_, out.task, realization_, data);
  for (const std::vector<double>& e : data.e) out.error.push_back(error_stats_fast(e));
  if (const auto due = scheduler_.task_finished(out.task, theta_)) {
    out.update_due = true;
    const MimoTaskData* first = due->second >= 0 ? &tasks_[previous] : &data;
    const MimoTaskData* second = due->second >= 0 ? &data : nullptr;
    try {
      apply_update(out, estimate_mimo_update(model_, estimator_, *first, second));
    } catch (const Error& e) {
      out.estimator_error = e.what();
      out.decisions.assign(model_.axes(), {false, std::string("no update: ") + e.what()});
    }
  }
  out.theta_after = theta_;
  return out;
}

void MimoSession::apply_update(MimoTaskOutcome& out, MimoUpdate update) {
  out.update = std::move(update);
  const Update& u = out.update->update;
  if (const auto kept = record_stop_verdict(config_.stop, u.delta, u.covariance, theta_covariance_,
                                            converged_after_, out)) {
    out.decisions.assign(model_.axes(), {false, *kept});
    return;
  }
  out.decisions = check_mimo_update(model_.cff, limits_, theta_, u.theta_next, names_, u.std);
  bool any = false;
  for (const UpdateDecision& d : out.decisions) any = any || d.accepted;
  if (!any) return;
  theta_ = apply_axis_decisions(model_.cff, theta_, u.theta_next, out.decisions);
  // The stop rule's theta^j covariance: the update's (for the entries of an axis that refused it
  // and kept its theta, an approximation).
  theta_covariance_ = u.covariance;
}

}  // namespace ffrig
