#include "ffrig/lab/session_report.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>

#include <algorithm>
#include <cmath>
#include <set>

namespace ffrig::lab {
namespace {

std::vector<std::vector<double>> pick_rows(const std::vector<std::vector<double>>& m,
                                           const std::vector<Eigen::Index>& rows) {
  std::vector<std::vector<double>> out;
  for (Eigen::Index i : rows)
    if (static_cast<std::size_t>(i) < m.size()) out.push_back(m[static_cast<std::size_t>(i)]);
  return out;
}

// (theta0 - theta_next)' C^-1 (theta0 - theta_next) of an update whose covariance C is kept and
// positive definite; none otherwise. Where C is right this is chi-squared with n_theta degrees
// of freedom, so its 95 % quantile bounds a region that holds theta0 in 95 % of the sessions,
// whatever the number of parameters. The intervals of n parameters all hold it in fewer (about
// 85 % for the five correlated ones of a rational two-mass basis): a session that had tuned would
// be called "not converged" one time in seven.
std::optional<double> theta0_chi2(const records::SessionUpdate& u, const Eigen::VectorXd& theta0) {
  const auto n = static_cast<std::size_t>(theta0.size());
  if (n == 0 || u.theta_next.size() != n || u.covariance.size() != n) return std::nullopt;
  Eigen::MatrixXd c(theta0.size(), theta0.size());
  Eigen::VectorXd d(theta0.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (u.covariance[i].size() != n) return std::nullopt;
    for (std::size_t k = 0; k < n; ++k)
      c(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = u.covariance[i][k];
    d[static_cast<Eigen::Index>(i)] = theta0[static_cast<Eigen::Index>(i)] - u.theta_next[i];
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() != Eigen::Success || !d.allFinite()) return std::nullopt;
  const double q = d.dot(llt.solve(d));
  return std::isfinite(q) ? std::optional<double>(q) : std::nullopt;
}

// `rows` empty: every parameter; else (a multi-axis session's axis, whose controller received the
// stacked update) the axis's parameters in the stacked theta, where the update has them all.
records::SessionUpdate update_row(const ffrig_lcm::theta_update_t& u,
                                  const std::vector<Eigen::Index>& rows) {
  const bool row = !rows.empty() && u.theta_next.size() > rows.size();
  const auto pick = [&](const std::vector<double>& v) {
    if (!row) return v;
    std::vector<double> out;
    for (Eigen::Index i : rows)
      out.push_back(static_cast<std::size_t>(i) < v.size() ? v[static_cast<std::size_t>(i)] : NAN);
    return out;
  };
  records::SessionUpdate r;
  r.task = u.task;
  r.second_task = u.second_task;
  r.method = u.method;
  r.theta_prev = pick(u.theta_prev);
  r.theta_next = pick(u.theta_next);
  r.delta = pick(u.delta);
  r.std = pick(u.std);
  const std::vector<double> low = pick(u.ci95_low), high = pick(u.ci95_high);
  for (std::size_t i = 0; i < low.size() && i < high.size(); ++i)
    r.ci95.push_back({low[i], high[i]});
  for (const std::vector<double>& line : row ? pick_rows(u.covariance, rows) : u.covariance)
    r.covariance.push_back(row ? pick(line) : line);
  r.cond = u.condition_number;
  r.residual_rms = u.residual_rms;
  r.samples = u.samples;
  r.bootstrap_steps = u.bootstrap_steps;
  r.warnings = u.warnings;
  return r;
}

// The commonest reason among the refusals, its first clause (the controller's reasons start with
// what happened, then the details after ';'). The cap is for a reason with no ';' at all; it is
// long enough that a clause naming a task file under an ordinary path is never cut, so the
// summary does not depend on where the session folder is.
std::string commonest(const std::vector<std::string>& reasons) {
  std::map<std::string, int> count;
  for (const std::string& r : reasons)
    ++count[r.substr(0, std::min(r.find(';'), std::size_t{1024}))];
  std::string best;
  int n = 0;
  for (const auto& [r, c] : count)
    if (c > n) best = r, n = c;
  return best;
}

// Updates that failed (issue 17): the session says so in its outcome and exit code. A task's
// update failed when the tuner refused the task, or when the controller refused every theta for
// it (its guard, a wrong task); a theta kept because tuning had converged (stop = "keep"/"end")
// is the stop rule working, not a failure, and an accepted theta after a refused one (a forged
// theta on the bus, then the tuner's) is a success.
struct UpdateFailures {
  std::map<std::int64_t, std::string> reasons;  ///< task -> why its update failed
};

bool kept_by_stop_rule(const ffrig_lcm::theta_decision_t& d) {
  return d.reason.rfind("converged after task", 0) == 0;  // the controller's kept-theta reason
}

UpdateFailures failed_updates(const SessionMessages& log) {
  UpdateFailures f;
  std::map<std::int64_t, bool> accepted;
  for (const auto& d : log.decisions) {
    if (d.accepted) {
      accepted[d.for_task] = true;
    } else if (!kept_by_stop_rule(d)) {
      accepted.emplace(d.for_task, false);
      f.reasons.emplace(d.for_task, "the controller refused its theta: " + d.reason);
    }
  }
  for (const auto& [task, r] : log.refusals)
    f.reasons.insert_or_assign(task, "the tuner refused it: " + r.reason);
  for (const auto& [task, ok] : accepted)
    if (ok) f.reasons.erase(task);
  return f;
}

std::vector<records::FailedUpdate> failures_list(const UpdateFailures& f) {
  std::vector<records::FailedUpdate> out;
  for (const auto& [task, reason] : f.reasons) out.push_back({task, reason});
  return out;
}

// Every warning the tuner's updates carried (theta_update_t.warnings: the bootstrap's cap, the
// model-set diagnostics, ...), in task order, each with its task and method.
std::vector<records::UpdateWarning> update_warnings(const SessionMessages& log) {
  std::vector<records::UpdateWarning> out;
  for (const auto& [task, u] : log.updates)
    for (const std::string& w : u.warnings) out.push_back({task, u.method, w});
  return out;
}

// "task 2: the tuner refused it: ...": the first failed update, its first clause.
std::string first_failure(const UpdateFailures& f) {
  const auto& [task, reason] = *f.reasons.begin();
  return fmt::format("task {}: {}", task,
                     reason.substr(0, std::min(reason.find(';'), std::size_t{120})));
}

// What the outcome line adds for failed updates (when some were applied: else the line is about
// them already) and for warnings; "" when there are none.
std::string failures_and_warnings(const UpdateFailures& f,
                                  const std::vector<records::UpdateWarning>& warnings,
                                  bool name_failures) {
  std::string s;
  if (name_failures && !f.reasons.empty())
    s += fmt::format("; {} updates failed ({})", f.reasons.size(), first_failure(f));
  if (!warnings.empty()) {
    const std::string& first = warnings[0].warning;
    s += fmt::format("; {} warnings (task {}: {})", warnings.size(), warnings[0].task,
                     first.substr(0, std::min(first.find(';'), std::size_t{120})));
  }
  return s;
}

}  // namespace

std::string hex_doubles(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:a}", i ? " " : "", v[i]);
  return s;
}

records::SessionRecord session_record(const SessionMessages& log,
                                      const std::map<std::int64_t, TaskFileStats>& files,
                                      const ReportContext& context) {
  // Every task the controller started or ended, in task order.
  std::set<std::int64_t> ids;
  for (const auto& [id, m] : log.starts) ids.insert(id);
  for (const auto& [id, m] : log.ends) ids.insert(id);
  std::map<std::int64_t, std::vector<const ffrig_lcm::theta_decision_t*>> decided;
  std::vector<std::string> refused_reasons;
  std::int64_t applied = 0, refused = 0;
  for (const auto& d : log.decisions) {
    decided[d.for_task].push_back(&d);
    if (d.accepted)
      ++applied;
    else
      ++refused, refused_reasons.push_back(d.reason);
  }

  std::vector<records::SessionTask> tasks;
  std::vector<double> theta_last;  // theta after the last task (its decision's, else its own)
  const ffrig_lcm::task_start_t* first_start =
      log.starts.empty() ? nullptr : &log.starts.begin()->second;
  for (std::int64_t id : ids) {
    records::SessionTask t;
    t.task = id;
    const auto s = log.starts.find(id);
    const auto e = log.ends.find(id);
    t.theta = s != log.starts.end() ? s->second.theta : e->second.theta;
    t.theta_hex = hex_doubles(t.theta);
    theta_last = t.theta;
    if (e != log.ends.end()) {
      t.end = records::task_end_record(e->second);  // the controller.json spelling
    } else {
      t.end.usable = false;
      t.end.reason = "no task end logged (the controller stopped during the task)";
    }
    if (const auto f = files.find(id); f != files.end())
      t.log = records::TaskFileError{f->second.file, f->second.error, f->second.rms_e,
                                     f->second.max_abs_e};
    for (const auto* d : decided[id]) {
      t.decisions.push_back({d->task, d->accepted != 0, d->reason});
      t.theta_after = d->theta;
      theta_last = d->theta;
    }
    if (const auto u = log.updates.find(id); u != log.updates.end())
      t.update = update_row(u->second, context.rows);
    if (const auto r = log.refusals.find(id); r != log.refusals.end()) t.refusal = r->second.reason;
    tasks.push_back(std::move(t));
  }

  std::vector<std::string> problems = log.problems;
  const bool ended = log.end.has_value();
  const bool complete = ended && log.end->complete != 0;
  if (ended && (log.end->updates_applied != applied || log.end->updates_refused != refused))
    problems.push_back(fmt::format(
        "the controller counted {} updates applied and {} refused; session.lcmlog holds {} and {} "
        "decisions (some were not logged)",
        log.end->updates_applied, log.end->updates_refused, applied, refused));
  if (ended) {  // the controller's counts are the decisions it made; the log may have lost one
    applied = log.end->updates_applied;
    refused = log.end->updates_refused;
  }
  const std::vector<double> final_theta = ended ? log.end->final_theta : theta_last;

  // The last update's 95 % interval against the true theta0.
  const records::SessionUpdate* last = nullptr;
  for (auto it = tasks.rbegin(); it != tasks.rend() && !last; ++it)
    if (it->update) last = &*it->update;
  const Eigen::VectorXd& theta0 = context.theta0;
  bool inside = last != nullptr && last->ci95.size() == static_cast<std::size_t>(theta0.size());
  for (Eigen::Index i = 0; inside && i < theta0.size(); ++i) {
    const auto& ci = last->ci95[static_cast<std::size_t>(i)];
    inside = ci[0] <= theta0[i] && theta0[i] <= ci[1];
  }
  const std::optional<double> chi2 = last ? theta0_chi2(*last, theta0) : std::nullopt;
  // Without a covariance (a session.json written before it was kept) the intervals decide.
  const bool inside_region =
      chi2 ? *chi2 <= boost::math::quantile(
                          boost::math::chi_squared(static_cast<double>(theta0.size())), 0.95)
           : inside;
  std::vector<double> relative_error;
  if (final_theta.size() == static_cast<std::size_t>(theta0.size()))
    for (std::size_t i = 0; i < final_theta.size(); ++i)
      relative_error.push_back(std::abs(final_theta[i] - theta0[static_cast<Eigen::Index>(i)]) /
                               std::abs(theta0[static_cast<Eigen::Index>(i)]));
  // A one-axis session: converged if theta0 is in the last update's joint 95 % region. An axis of a
  // multi-axis session: the stop rule's verdict, as ffrig-session's record says it (its
  // controller tested the stacked update, every axis alike); theta0 of its row need not be where
  // its entries converge (a stage tuned without its coupling entries converges elsewhere).
  const bool converged = context.rows.empty() ? inside_region && complete && applied > 0
                                              : ended && log.end->converged_after >= 0;

  std::string stop_reason;
  if (!ended)
    stop_reason =
        "no session end in session.lcmlog: the controller did not finish (killed, or "
        "still running)";
  else if (!complete)
    stop_reason = log.end->reason;
  // The outcome counts tasks (one update due each), not decisions: a task whose theta the guard
  // refused has a second decision when its wait ends (the no-theta policy's), and "0 of 6
  // updates" for 3 tasks would count the same update twice. The reason is that of the theta
  // refused (a decision from a task: task >= 0), else of the policy's decision.
  std::map<std::int64_t, const ffrig_lcm::theta_decision_t*> refusal_of;
  std::set<std::int64_t> accepted_tasks;
  for (const auto& d : log.decisions) {
    if (d.accepted) {
      accepted_tasks.insert(d.for_task);
      continue;
    }
    auto [it, fresh] = refusal_of.emplace(d.for_task, &d);
    if (!fresh && it->second->task < 0 && d.task >= 0) it->second = &d;
  }
  std::vector<std::string> task_refusals;
  for (const auto& [task, d] : refusal_of)
    if (!accepted_tasks.count(task)) task_refusals.push_back(d->reason);
  const auto refused_tasks = static_cast<std::int64_t>(task_refusals.size());
  const auto tasks_decided = static_cast<std::int64_t>(accepted_tasks.size()) + refused_tasks;
  const std::string why = commonest(task_refusals.empty() ? refused_reasons : task_refusals);
  // A frozen evaluation ([controller] frozen) tunes nothing by design: its outcome is the error
  // its tasks ran with, over the samples of every task file (an equal-length mean of rms^2).
  const bool frozen = ended && log.end->frozen != 0;
  bool every_task_measured = !tasks.empty();
  double sum_rms2 = 0.0, max_abs_e = 0.0;
  for (const records::SessionTask& t : tasks) {
    if (!t.log || t.log->error || t.end.status != ffrig_lcm::task_end_t::STATUS_COMPLETE) {
      every_task_measured = false;
      continue;
    }
    sum_rms2 += t.log->rms_e * t.log->rms_e;
    max_abs_e = std::max(max_abs_e, t.log->max_abs_e);
  }
  const double rms_e =
      tasks.empty() ? 0.0 : std::sqrt(sum_rms2 / static_cast<double>(tasks.size()));
  const bool evaluated = frozen && complete && every_task_measured;
  const UpdateFailures failures = failed_updates(log);
  std::vector<records::UpdateWarning> warnings = update_warnings(log);
  std::string outcome;
  if (frozen) {
    outcome = fmt::format("frozen evaluation, nothing tuned: {} tasks with theta = [{}]",
                          tasks.size(), fmt::join(final_theta, ", "));
    if (evaluated)
      outcome += fmt::format(", rms e = {:.4e} m, max |e| = {:.4e} m", rms_e, max_abs_e);
    else if (!complete)
      outcome += "; stopped early (" + stop_reason + ")";
    else
      outcome += "; incomplete: a task stopped or its task file is missing or unreadable";
    if (refused) outcome += fmt::format("; {} thetas sent to it were refused", refused);
  } else if (applied == 0) {
    const auto failed = static_cast<std::int64_t>(failures.reasons.size());
    outcome =
        fmt::format("0 of {} updates applied: {}", std::max(failed, tasks_decided),
                    refused_tasks ? fmt::format("every task refused ({})", why)
                    : failed      ? fmt::format("every update failed ({})", first_failure(failures))
                                  : std::string("no update came"));
    if (!complete) outcome += "; the session stopped early (" + stop_reason + ")";
  } else {
    // A session whose updates failed does not call itself complete (issue 17).
    outcome = fmt::format("{}: {} tasks, {} updates applied",
                          !complete                  ? "stopped early"
                          : failures.reasons.empty() ? "complete"
                                                     : "updates failed",
                          tasks.size(), applied);
    if (refused_tasks) outcome += fmt::format(", {} refused ({})", refused_tasks, why);
    outcome += converged ? ", converged" : ", not converged";
    if (!complete) outcome += " (" + stop_reason + ")";
  }
  outcome += failures_and_warnings(failures, warnings, applied > 0 && !frozen);
  if (!problems.empty())
    outcome += fmt::format("; {} problems in the logs (see session.json)", problems.size());
  const bool tuned = applied > 0 && complete && !frozen;

  records::SessionRecord r;
  r.outcome = outcome;
  r.tuned = tuned;
  r.ok = (tuned && failures.reasons.empty()) || evaluated;  // no update failed, or evaluated
  r.failed_updates = failures_list(failures);
  r.warnings = std::move(warnings);
  r.frozen = frozen;
  r.evaluated = evaluated;
  if (evaluated) r.evaluation_rms_e = rms_e, r.evaluation_max_abs_e = max_abs_e;
  r.updates_applied = applied;
  r.updates_refused = refused;
  r.complete = complete;
  r.stop_reason = stop_reason;
  r.session = context.session;
  r.config = context.config;
  if (first_start) {
    r.method = first_start->method;
    r.clock = first_start->clock_mode;
    r.seed = first_start->seed;
    r.theta_names = first_start->theta_names;
  }
  r.theta_units = context.theta_units;
  r.theta0.assign(theta0.data(), theta0.data() + theta0.size());
  r.final_theta = final_theta;
  r.final_theta_hex = hex_doubles(final_theta);
  r.relative_error = std::move(relative_error);
  r.theta0_in_last_ci95 = inside;
  r.theta0_chi2 = chi2;
  r.theta0_in_last_region95 = inside_region;
  r.converged = converged;
  if (ended) r.converged_after = log.end->converged_after, r.tasks_planned = log.end->tasks_planned;
  r.tasks = std::move(tasks);
  r.problems = std::move(problems);
  return r;
}

nlohmann::json build_session_report(const SessionMessages& log,
                                    const std::map<std::int64_t, TaskFileStats>& files,
                                    const ReportContext& context) {
  return records::to_json(session_record(log, files, context));
}

}  // namespace ffrig::lab
