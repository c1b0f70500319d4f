#include "ffrig/session.hpp"

#include <cmath>

#include <fmt/format.h>

#include "ffrig/error_stats_fast.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/feedforward_guard.hpp"
#include "ffrig/interleaved_loop.hpp"
#include "stop_verdict.hpp"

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
  // A multi-axis stage runs in MimoSession (mimo_session.hpp); one axis of [[axes]] here as
  // single_axis_config(c).
  require_one_axis(c, "the one-axis engine (InProcessSession)");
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

TaskData& InProcessSession::begin_next_task(TaskOutcome& out, int& previous,
                                            std::uint64_t& r_from) {
  previous = last_;
  // Only m2 estimates from two tasks; the others reuse one buffer (half the memory a Monte
  // Carlo worker streams through).
  last_ = tasks_per_update(config_.estimator.method) == 2 ? 1 - last_ : 0;
  filled_[last_].reset();
  r_from = r_from_[last_];
  r_from_[last_] = 0;
  out.task = next_task_++;
  out.theta = theta_;
  return tasks_[last_];
}

void InProcessSession::apply_update(TaskOutcome& out, std::optional<Update> update,
                                    const std::string& error) {
  if (update) {
    out.update = std::move(update);
    if (const auto kept =
            record_stop_verdict(config_.stop, out.update->delta, out.update->covariance,
                                theta_covariance_, converged_after_, out)) {
      // keep / end: the insignificant update and every later one leave theta as it is.
      out.decision = {false, *kept};
    } else {
      out.decision = check_update(config_.limits, theta_, out.update->theta_next,
                                  config_.basis.names(), out.update->std);
      // A rational Cff(theta) with an unstable A(theta) or (Cfb + Cff(theta))^-1 is never applied
      // (feedforward_guard.hpp).
      if (const std::string unstable =
              refused_feedforward(config_.basis, config_.feedback, out.update->theta_next);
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
                                    TaskOutcome* outcomes, const int* previous,
                                    const std::vector<double>* shared_r,
                                    std::uint64_t shared_r_loop) {
  UpdateRequest requests[kMaxInterleaved];
  bool due[kMaxInterleaved] = {};
  for (std::size_t i = 0; i < count; ++i) {
    InProcessSession& s = *sessions[i];
    TaskOutcome& out = outcomes[i];
    const TaskData& data = s.tasks_[s.last_];
    // The superposed loop's fill has the statistics of finite data already (the same bits).
    const auto seen_finite = [&](int buffer) {
      return s.filled_[buffer].has_value() && s.filled_[buffer]->finite;
    };
    out.error = seen_finite(s.last_) ? s.filled_[s.last_]->error : error_stats_fast(data.e);
    if (const auto d = s.scheduler_.task_finished(out.task, s.theta_)) {
      out.update_due = due[i] = true;
      const bool two = d->second >= 0;
      requests[i].second = two ? &data : nullptr;
      requests[i].task = two ? &s.tasks_[previous[i]] : &data;
      requests[i].finite = seen_finite(s.last_) && (!two || seen_finite(previous[i]));
      const bool r_shared = shared_r && s.r_from_[s.last_] == shared_r_loop &&
                            (!two || s.r_from_[previous[i]] == shared_r_loop);
      requests[i].shared_r = r_shared ? shared_r : nullptr;
      // The loop's reference never changes, and both buffers hold it (r_from_).
      requests[i].shared_r_id = r_shared ? shared_r_loop : 0;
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
  std::uint64_t r_from = 0;
  TaskData& data = begin_next_task(out, previous, r_from);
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
    std::uint64_t r_from = 0;
    TaskData& data = s.begin_next_task(outcomes[i], previous[i], r_from);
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
    std::uint64_t r_from = 0;
    TaskData& data = s.begin_next_task(outcomes[i], previous[i], r_from);
    // A buffer this loop filled before holds its reference still: no compare, no copy.
    s.filled_[s.last_] =
        loop.fill_task(s.theta_, outcomes[i].task, *unforced[i], data, r_from == loop.id());
    s.r_from_[s.last_] = loop.id();
  }
  finish_tasks(sessions, count, outcomes, previous, &loop.reference(), loop.id());
}

}  // namespace ffrig
