#include "theta_intake.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/theta_decision_t.hpp>

#include <cmath>
#include <cstdio>

#include "ffrig/feedforward_guard.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {
ThetaIntake::ThetaIntake(ControllerPorts ports, MidTaskInbox& inbox, TaskRepair& repair,
                         SessionSummary& summary)
    : ports_(ports),
      inbox_(inbox),
      repair_(repair),
      summary_(summary),
      theta_(ports.config.rig.theta_init),
      names_(ports.config.rig.basis.names()),
      rows_(ports.axis ? axis_parameters(ports.axis->model.cff, ports.axis->axis)
                       : std::vector<Eigen::Index>()) {}

Eigen::VectorXd ThetaIntake::own(const std::vector<double>& v) const {
  return ports_.axis ? select(to_vector(v), rows_) : to_vector(v);
}

void ThetaIntake::refuse_mid_task_arrivals() {
  inbox_.decode_kept();
  for (const auto& m : inbox_.thetas()) {
    if (repeated_theta(m)) continue;
    const std::string reason = fmt::format(
        "theta from task {} arrived while task {} ran; theta changes only between "
        "tasks and must come from the task just run",
        m.task, inbox_.arrived_during_task());
    decide(m.task, inbox_.arrived_during_task(), false, reason);
  }
  inbox_.clear();
  inbox_.report_dropped();
}

std::string ThetaIntake::wrong_update(const ffrig_lcm::theta_update_t& m,
                                      const UpdateScheduler::Due& due) const {
  const auto method = ports_.config.rig.estimator.method;
  const bool pair = due.second >= 0;
  if (m.task != due.first || (pair && m.second_task != due.second) ||
      (!pair && m.second_task >= 0)) {
    const std::string from = m.second_task >= 0
                                 ? fmt::format("tasks {} and {}", m.task, m.second_task)
                                 : fmt::format("task {}", m.task);
    const std::string want = pair ? fmt::format("tasks {} and {}", due.first, due.second)
                                  : fmt::format("task {}", due.first);
    return fmt::format("it was computed from {}, the controller waits for an update from {}", from,
                       want);
  }
  if (m.method != method_name(method))
    return fmt::format("it was computed with method '{}', the session tunes with '{}'", m.method,
                       method_name(method));
  // A multi-axis rig: the stacked update of every axis (the stop rule tests all of it, as the
  // engine does); this axis's row of it is what the task ran with and what is applied.
  const std::size_t n =
      ports_.axis ? ports_.axis->model.cff.size() : static_cast<std::size_t>(theta_.size());
  if (static_cast<std::size_t>(m.n_theta) != n || m.theta_prev.size() != n)
    return ports_.axis
               ? fmt::format("it has {} parameters, the stage's stacked theta {}", m.n_theta, n)
               : fmt::format("it has {} parameters, the basis {}", m.n_theta, n);
  if (own(m.theta_prev) != theta_)
    return fmt::format("its theta_prev {} is not the theta {} the task ran with",
                       format_theta(own(m.theta_prev)), format_theta(theta_));
  return "";
}

void ThetaIntake::decide(std::int64_t from_task, std::int64_t for_task, bool accepted,
                         const std::string& reason) {
  ffrig_lcm::theta_decision_t d{};
  d.utime = utime_now();
  d.task = from_task;
  d.for_task = for_task;
  d.accepted = accepted ? 1 : 0;
  d.reason = reason;
  d.n_theta = static_cast<int32_t>(theta_.size());
  d.theta = to_std(theta_);
  ports_.signer.publish(ports_.control, channel::kThetaDecision, d);
  if (accepted)
    fmt::print("ffrig-controller: theta from task {} applied: theta = {}\n", from_task,
               format_theta(theta_));
  else
    fmt::print(stderr,
               "ffrig-controller: theta message from task {} rejected: {}; theta stays {}\n",
               from_task, reason, format_theta(theta_));
  std::fflush(stdout);
  SummaryDecision recorded{from_task, accepted, reason, std::nullopt};
  // An applied theta's latency (last sample -> decided), for the benches (bench_rig.py).
  if (accepted) recorded.latency_ms = static_cast<double>(last_theta_latency_us_) / 1000.0;
  summary_.record_decision(for_task, recorded, d.theta);
}

AfterTask ThetaIntake::await_update(const UpdateScheduler::Due& due, std::int64_t last_sample_ns) {
  const auto& config = ports_.config;
  const auto& cs = config.process.controller;
  ports_.heartbeat.set_state(state::kWaitingForTheta);
  std::int64_t deadline = monotonic_ns() + seconds_ns(cs.theta_timeout);
  std::int64_t next_reask = monotonic_ns() + seconds_ns(cs.theta_reask_after);
  const std::int64_t for_task = due.second >= 0 ? due.second : due.first;
  // A theta the guard refuses is not an answer: anyone on the bus can send one for the right
  // task, so the controller keeps waiting for an acceptable one until the deadline.
  bool guard_refused = false;
  for (;;) {
    for (const auto& m : inbox_.thetas()) {
      if (repeated_theta(m)) continue;
      const std::string wrong = wrong_update(m, due);
      if (!wrong.empty()) {
        decide(m.task, for_task, false, wrong);
        continue;
      }
      // The stop rule (core/stop_rule.hpp), as the in-process session applies it.
      Eigen::MatrixXd cov(m.n_theta, m.n_theta);
      for (Eigen::Index i = 0; i < cov.rows(); ++i)
        for (Eigen::Index j = 0; j < cov.cols(); ++j)
          cov(i, j) = m.covariance[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      const StopVerdict stop = apply_stop_rule(config.rig.stop, to_vector(m.delta), cov,
                                               theta_covariance_, for_task, converged_after_);
      if (stop.converged)
        fmt::print(
            "ffrig-controller: converged after task {} (Wald T = {:.3g} <= {:.3g} at level "
            "{:g}; stop = \"{}\")\n",
            for_task, stop.wald.statistic, stop.wald.critical, config.rig.stop.level,
            stop_policy_name(config.rig.stop.policy));
      if (stop.keep_theta) {
        // keep / end: the insignificant update and every later one leave theta as it is.
        decide(m.task, for_task, false, theta_kept_reason(config.rig.stop, converged_after_));
        inbox_.clear();
        return stop.end_session ? AfterTask::kConverged : AfterTask::kContinue;
      }
      const Eigen::VectorXd next = own(m.theta_next);
      // The engine's guard: check_update, or on a multi-axis rig this axis's decision as
      // check_mimo_update makes it (one wording of a refusal).
      UpdateDecision verdict =
          ports_.axis ? check_axis_update(ports_.axis->model.cff, ports_.axis->axis,
                                          config.rig.limits, theta_, next, names_, own(m.std))
                      : check_update(config.rig.limits, theta_, next, names_, own(m.std));
      // A rational Cff(theta) with an unstable A(theta) or (Cfb + Cff(theta))^-1 is never applied
      // (feedforward_guard.hpp).
      if (const std::string unstable =
              refused_feedforward(config.rig.basis, config.rig.feedback, next);
          verdict.accepted && !unstable.empty())
        verdict = {false, unstable};
      if (!verdict.accepted) {
        decide(m.task, for_task, false, verdict.reason + "; still waiting for an acceptable theta");
        guard_refused = true;
        continue;
      }
      last_theta_latency_us_ = (monotonic_ns() - last_sample_ns) / 1000;
      theta_ = next;
      theta_covariance_ = cov;
      canonicalize_zeros(theta_);
      decide(m.task, for_task, true, "");
      fmt::print("ffrig-controller: last sample of task {} -> theta decided: {:.1f} ms\n", for_task,
                 static_cast<double>(last_theta_latency_us_) / 1000.0);
      inbox_.clear();
      return stop.end_session ? AfterTask::kConverged : AfterTask::kContinue;
    }
    inbox_.thetas().clear();
    for (const auto& r : inbox_.refusals()) {
      if (r.task == due.first || r.task == due.second) {
        const std::string why = fmt::format("the tuner refused task {}: {}", r.task, r.reason);
        inbox_.refusals().clear();
        return no_theta(due, why);
      }
      fmt::print(stderr, "ffrig-controller: tuner refusal for task {} ignored (waiting on {})\n",
                 r.task, for_task);
    }
    inbox_.refusals().clear();
    if (shutdown_requested()) return AfterTask::kStop;
    repair_.reask_theta(next_reask);
    if (monotonic_ns() >= deadline) {
      if (guard_refused) {
        // A theta for the task came and the guard refused it: the next task runs with the same
        // theta, whatever the no-theta policy (the tuner has answered; none better will come).
        decide(-1, for_task, false,
               fmt::format("no acceptable theta from task {} within {} s; the next task runs "
                           "with the same theta",
                           for_task, cs.theta_timeout));
        return AfterTask::kContinue;
      }
      const std::string why = fmt::format("no theta from task {} within {} s on {}", for_task,
                                          cs.theta_timeout, channel::kTheta);
      if (cs.no_theta == NoThetaPolicy::kWait) {
        fmt::print(stderr, "ffrig-controller: {}; no-theta policy 'wait': still waiting\n", why);
        deadline = monotonic_ns() + seconds_ns(cs.theta_timeout);
      } else {
        return no_theta(due, why);
      }
    }
    ports_.bus.handle_within(20'000'000);
  }
}

void ThetaIntake::refuse_while_frozen(std::int64_t task) {
  ports_.bus.handle_ready();  // what has arrived so far; nothing is waited for
  for (const auto& m : inbox_.thetas()) {
    if (repeated_theta(m)) continue;
    decide(m.task, task, false,
           "frozen evaluation ([controller] frozen); theta stays [tuning] theta_init");
  }
  inbox_.clear();  // nothing was asked for: a refusal changes nothing
}

AfterTask ThetaIntake::no_theta(const UpdateScheduler::Due& due, const std::string& why) {
  const auto policy = ports_.config.process.controller.no_theta;
  const std::int64_t for_task = due.second >= 0 ? due.second : due.first;
  if (policy == NoThetaPolicy::kWait) {
    // A refusal is an answer: waiting longer would never bring a theta for this task.
    decide(-1, for_task, false,
           why +
               "; no-theta policy 'wait' cannot apply to a refused task: "
               "the next task runs with the same theta");
    return AfterTask::kContinue;
  }
  if (policy == NoThetaPolicy::kRepeat) {
    decide(-1, for_task, false,
           why + "; no-theta policy 'repeat': the next task runs with the same theta");
    return AfterTask::kContinue;
  }
  decide(-1, for_task, false, why + "; no-theta policy 'stop': the session ends");
  return AfterTask::kStop;
}

bool ThetaIntake::repeated_theta(const ffrig_lcm::theta_update_t& m) {
  // The tuner sends an answer again byte for byte; any other message for the same task is
  // judged on its own.
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::pair<std::int64_t, std::uint64_t> id{m.task, fnv1a64(bytes.data(), bytes.size())};
  if (seen_thetas_.insert(id).second) return false;
  fmt::print(stderr, "ffrig-controller: theta from task {} again (already decided): ignored\n",
             m.task);
  return true;
}

}  // namespace ffrig::rig
