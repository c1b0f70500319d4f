#include "ffrig/session.hpp"

#include <cmath>

#include <fmt/format.h>

#include "ffrig/error_stats_fast.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/feedforward_guard.hpp"
#include "ffrig/interleaved_loop.hpp"

namespace ffrig {

std::optional<UpdateScheduler::Due> UpdateScheduler::task_finished(std::int64_t task,
                                                                   const Eigen::VectorXd& theta) {
  if (tasks_per_update(method_) == 1) return Due{task, -1};
  if (pending_ && pending_->second == theta) {
    const Due due{pending_->first, task};
    pending_.reset();
    return due;
  }
  pending_ = std::make_pair(task, theta);
  return std::nullopt;
}

namespace {
const RigConfig& validated(const RigConfig& c) {
  validate(c);
  return c;
}

}  // namespace

InProcessSession::InProcessSession(const RigConfig& config, std::uint64_t realization)
    : config_(validated(config)),
      model_(loop_model(config_)),
      realization_(realization),
      controller_(config_.feedback, config_.basis, reference_signal(config_)),
      plant_(*model_.true_plant, config_.noise, config_.feedback, config_.seed,
             extended_plant(config_)),
      scheduler_(config_.estimator.method),
      theta_(config_.theta_init),
      estimation_key_(estimation_key(model_, config_.estimator)) {}

void InProcessSession::restart(std::uint64_t realization) {
  realization_ = realization;
  scheduler_.reset();
  theta_ = config_.theta_init;
  theta_covariance_.resize(0, 0);
  next_task_ = 0;
  converged_after_ = -1;
  last_ = 1;
}

TaskData& InProcessSession::begin_next_task(TaskOutcome& out, int& previous) {
  previous = last_;
  // Only m2 estimates from two tasks; the others reuse one buffer (half the memory a Monte
  // Carlo worker streams through).
  last_ = tasks_per_update(config_.estimator.method) == 2 ? 1 - last_ : 0;
  out.task = next_task_++;
  out.theta = theta_;
  return tasks_[last_];
}

void InProcessSession::apply_update(TaskOutcome& out, std::optional<Update> update,
                                    const std::string& error) {
  if (update) {
    out.update = std::move(update);
    const StopVerdict stop =
        apply_stop_rule(config_.stop, out.update->delta, out.update->covariance, theta_covariance_,
                        out.task, converged_after_);
    out.wald = stop.wald;
    out.converged = stop.converged;
    out.session_ends = stop.converged && stop.end_session;
    if (stop.keep_theta) {
      // keep / end: the insignificant update and every later one leave theta as it is.
      out.theta_kept = true;
      out.decision = {false, fmt::format("converged after task {} (stop = \"{}\"): theta kept",
                                         converged_after_, stop_policy_name(config_.stop.policy))};
    } else {
      out.decision = check_update(config_.limits, theta_, out.update->theta_next,
                                  config_.basis.names(), out.update->std);
      // A rational Cff(theta) with an unstable A(theta) is never applied (feedforward_guard.hpp).
      if (const std::string unstable = unstable_feedforward(config_.basis, out.update->theta_next);
          out.decision.accepted && !unstable.empty())
        out.decision = {false, unstable};
      if (out.decision.accepted) {
        theta_ = out.update->theta_next;
        theta_covariance_ = out.update->covariance;
        canonicalize_zeros(theta_);
      }
    }
  } else {
    out.estimator_error = error;
    out.decision = {false, "no update: " + error};
  }
  out.theta_after = theta_;
}

void InProcessSession::finish_tasks(InProcessSession* const* sessions, std::size_t count,
                                    TaskOutcome* outcomes, const int* previous) {
  UpdateRequest requests[kMaxInterleaved];
  bool due[kMaxInterleaved] = {};
  for (std::size_t i = 0; i < count; ++i) {
    InProcessSession& s = *sessions[i];
    TaskOutcome& out = outcomes[i];
    const TaskData& data = s.tasks_[s.last_];
    out.error = error_stats_fast(data.e);
    if (const auto d = s.scheduler_.task_finished(out.task, s.theta_)) {
      out.update_due = due[i] = true;
      requests[i].second = d->second >= 0 ? &data : nullptr;
      requests[i].task = d->second >= 0 ? &s.tasks_[previous[i]] : &data;
    }
  }
  // Sessions that estimate alike (the same method on the same model) go in one batch.
  std::size_t lane_of[kMaxInterleaved];
  UpdateRequest batch[kMaxInterleaved];
  UpdateAttempt attempts[kMaxInterleaved];
  bool done[kMaxInterleaved] = {};
  for (std::size_t i = 0; i < count; ++i) {
    if (!due[i] || done[i]) continue;
    std::size_t n = 0;
    for (std::size_t j = i; j < count; ++j)
      if (due[j] && !done[j] && sessions[j]->estimation_key_ == sessions[i]->estimation_key_) {
        lane_of[n] = j;
        batch[n++] = requests[j];
        done[j] = true;
      }
    InProcessSession& lead = *sessions[i];
    estimate_updates(lead.model_, lead.config_.estimator, batch, n, lead.cache_, attempts);
    for (std::size_t l = 0; l < n; ++l) {
      std::string error;
      if (attempts[l].error) {
        try {
          std::rethrow_exception(attempts[l].error);
        } catch (const Error& err) {
          error = err.what();
        }
      }
      sessions[lane_of[l]]->apply_update(outcomes[lane_of[l]], std::move(attempts[l].update),
                                         error);
    }
  }
  for (std::size_t i = 0; i < count; ++i)
    if (!due[i]) outcomes[i].theta_after = sessions[i]->theta_;
}

TaskOutcome InProcessSession::run_next_task() {
  TaskOutcome out;
  int previous = 0;
  TaskData& data = begin_next_task(out, previous);
  run_task(controller_, plant_, theta_, out.task, realization_, data);
  InProcessSession* self = this;
  finish_tasks(&self, 1, &out, &previous);
  return out;
}

void InProcessSession::run_next_tasks(InProcessSession* const* sessions, std::size_t count,
                                      TaskOutcome* outcomes) {
  if (count > kMaxInterleaved)
    throw ConfigError("run_next_tasks: at most " + std::to_string(kMaxInterleaved) +
                      " sessions at once, not " + std::to_string(count));
  LoopLane lanes[kMaxInterleaved];
  int previous[kMaxInterleaved];
  for (std::size_t i = 0; i < count; ++i) {
    InProcessSession& s = *sessions[i];
    outcomes[i] = TaskOutcome{};
    TaskData& data = s.begin_next_task(outcomes[i], previous[i]);
    lanes[i] = {&s.controller_, &s.plant_, &s.theta_, outcomes[i].task, s.realization_, &data};
  }
  run_tasks(lanes, count);
  finish_tasks(sessions, count, outcomes, previous);
}

void InProcessSession::run_next_tasks(InProcessSession* const* sessions, std::size_t count,
                                      const SuperposedLoop& loop,
                                      const std::vector<double>* const* unforced,
                                      TaskOutcome* outcomes) {
  if (count > kMaxInterleaved)
    throw ConfigError("run_next_tasks: at most " + std::to_string(kMaxInterleaved) +
                      " sessions at once, not " + std::to_string(count));
  int previous[kMaxInterleaved];
  for (std::size_t i = 0; i < count; ++i) {
    InProcessSession& s = *sessions[i];
    if (loop.samples() != s.config_.samples)
      throw LengthMismatchError("run_next_tasks: the superposed loop has " +
                                std::to_string(loop.samples()) + " samples a task, the session " +
                                std::to_string(s.config_.samples));
    outcomes[i] = TaskOutcome{};
    TaskData& data = s.begin_next_task(outcomes[i], previous[i]);
    loop.fill_task(s.theta_, outcomes[i].task, *unforced[i], data);
  }
  finish_tasks(sessions, count, outcomes, previous);
}

}  // namespace ffrig
