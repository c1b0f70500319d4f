#include "ffrig/session.hpp"

#include <cmath>

#include "ffrig/errors.hpp"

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

ErrorStats error_stats(const std::vector<double>& e) {
  ErrorStats s;
  double sum2 = 0.0;
  for (double v : e) {
    sum2 += v * v;
    s.max_abs = std::max(s.max_abs, std::abs(v));
  }
  s.rms = e.empty() ? 0.0 : std::sqrt(sum2 / static_cast<double>(e.size()));
  return s;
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
      plant_(*model_.true_plant, config_.noise, config_.feedback, config_.seed),
      scheduler_(config_.estimator.method),
      theta_(config_.theta_init) {}

void InProcessSession::restart(std::uint64_t realization) {
  realization_ = realization;
  scheduler_.reset();
  theta_ = config_.theta_init;
  next_task_ = 0;
  last_ = 1;
}

TaskData& InProcessSession::begin_next_task(TaskOutcome& out, int& previous) {
  previous = last_;
  last_ = 1 - last_;
  out.task = next_task_++;
  out.theta = theta_;
  return tasks_[last_];
}

void InProcessSession::finish_task(TaskOutcome& out, int previous) {
  TaskData& data = tasks_[last_];
  out.error = error_stats(data.e);
  if (const auto due = scheduler_.task_finished(out.task, theta_)) {
    out.update_due = true;
    try {
      const TaskData* second = due->second >= 0 ? &data : nullptr;
      const TaskData& first = due->second >= 0 ? tasks_[previous] : data;
      out.update = estimate_update(model_, config_.estimator, first, second, cache_);
      out.decision =
          check_update(config_.limits, theta_, out.update->theta_next, config_.basis.names());
      if (out.decision.accepted) theta_ = out.update->theta_next;
    } catch (const Error& err) {
      out.estimator_error = err.what();
      out.decision = {false, "no update: " + out.estimator_error};
    }
  }
  out.theta_after = theta_;
}

TaskOutcome InProcessSession::run_next_task() {
  TaskOutcome out;
  int previous = 0;
  TaskData& data = begin_next_task(out, previous);
  run_task(controller_, plant_, theta_, out.task, realization_, data);
  finish_task(out, previous);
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
  for (std::size_t i = 0; i < count; ++i) sessions[i]->finish_task(outcomes[i], previous[i]);
}

}  // namespace ffrig
