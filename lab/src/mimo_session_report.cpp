#include "ffrig/lab/mimo_session_report.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "ffrig/errors.hpp"
#include "ffrig/lab/session_report.hpp"

namespace ffrig::lab {
namespace {

// The axes' rows (each in its row's order) put back in the stacked order.
std::vector<double> stack(const std::vector<const std::vector<double>*>& rows,
                          const MimoReportContext& c) {
  std::vector<double> out(c.theta_names.size(), 0.0);
  for (std::size_t a = 0; a < rows.size(); ++a) {
    const std::vector<Eigen::Index>& at = c.axis_parameters[a];
    if (rows[a]->size() != at.size())
      throw ConfigError(fmt::format("axis {}: {} parameters in its report, its row has {}",
                                    c.axis_names[a], rows[a]->size(), at.size()));
    for (std::size_t i = 0; i < at.size(); ++i)
      out.at(static_cast<std::size_t>(at[i])) = (*rows[a])[i];
  }
  return out;
}

double task_rms(const records::SessionTask& t) {
  return t.log && !t.log->error ? t.log->rms_e : t.end.error_rms;
}

// Task `id` of every axis (nullptr where an axis did not log it).
std::vector<const records::SessionTask*> task_of_axes(
    const std::vector<records::SessionRecord>& axes, std::int64_t id) {
  std::vector<const records::SessionTask*> out;
  for (const records::SessionRecord& r : axes) {
    const auto it = std::find_if(r.tasks.begin(), r.tasks.end(),
                                 [&](const records::SessionTask& t) { return t.task == id; });
    out.push_back(it == r.tasks.end() ? nullptr : &*it);
  }
  return out;
}

records::SessionTask stacked_task(const std::vector<const records::SessionTask*>& of,
                                  const MimoReportContext& c) {
  records::SessionTask t = *of[0];
  std::vector<const std::vector<double>*> theta;
  for (const records::SessionTask* a : of) theta.push_back(&a->theta);
  t.theta = stack(theta, c);
  t.theta_hex = hex_doubles(t.theta);
  double sum = 0.0;  // the task's rms(e) over every axis's samples, as ffrig-session's
  for (const records::SessionTask* a : of) sum += task_rms(*a) * task_rms(*a);
  t.end.error_rms = std::sqrt(sum / static_cast<double>(of.size()));
  // Each axis's controller counts its own late ticks (axes[].overruns); the stage's task has
  // every axis's, not axis 0's alone.
  t.end.overruns = 0;
  for (const records::SessionTask* a : of) t.end.overruns += a->end.overruns;
  t.log.reset();  // one file per axis: each axis's report names its own
  t.decisions.clear();
  for (const records::SessionTask* a : of)
    for (const records::SessionDecision& d : a->decisions) t.decisions.push_back(d);
  t.theta_after.reset();
  if (std::all_of(of.begin(), of.end(),
                  [](const records::SessionTask* a) { return a->theta_after.has_value(); })) {
    std::vector<const std::vector<double>*> after;
    for (const records::SessionTask* a : of) after.push_back(&*a->theta_after);
    t.theta_after = stack(after, c);
  }
  t.update.reset();  // each axis's report has its row's update
  t.refusal.reset();
  for (std::size_t a = 0; a < of.size(); ++a)
    if (of[a]->refusal && !t.refusal)
      t.refusal = fmt::format("axis {}: {}", c.axis_names[a], *of[a]->refusal);
  return t;
}

}  // namespace

records::SessionRecord mimo_session_record(const std::vector<records::SessionRecord>& axes,
                                           const MimoReportContext& c) {
  if (axes.empty() || axes.size() != c.axis_names.size() ||
      axes.size() != c.axis_parameters.size() || axes.size() != c.lambda.size())
    throw ConfigError(fmt::format("{} axis reports for {} axes", axes.size(), c.axis_names.size()));
  records::SessionRecord r = axes[0];
  r.theta0_chi2.reset();
  r.session = c.session;
  r.config = c.config;
  r.theta_names = c.theta_names;
  r.theta_units.reset();
  r.feedback.reset();
  r.evaluations.reset();
  r.failed_updates.clear();
  r.warnings.clear();
  r.problems.clear();
  std::vector<std::string> outcomes;
  std::vector<const std::vector<double>*> finals;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    const records::SessionRecord& x = axes[a];
    const std::string& name = c.axis_names[a];
    outcomes.push_back(fmt::format("axis {}: {}", name, x.outcome));
    r.tuned = r.tuned && x.tuned;
    r.ok = r.ok && x.ok;
    r.complete = r.complete && x.complete;
    r.converged = r.converged && x.converged;
    r.theta0_in_last_ci95 = r.theta0_in_last_ci95 && x.theta0_in_last_ci95;
    // Each axis's region is of its own row's parameters: their AND, and no one chi-squared.
    r.theta0_in_last_region95 = r.theta0_in_last_region95 && x.theta0_in_last_region95;
    // As ffrig-session's record: the task the stop rule said converged after, absent if not.
    if (r.converged_after && x.converged_after && *x.converged_after >= 0)
      r.converged_after = std::max(*r.converged_after, *x.converged_after);
    else
      r.converged_after.reset();
    r.updates_applied = std::min(r.updates_applied, x.updates_applied);
    r.updates_refused = std::max(r.updates_refused, x.updates_refused);
    if (r.stop_reason.empty() && !x.stop_reason.empty())
      r.stop_reason = fmt::format("axis {}: {}", name, x.stop_reason);
    for (const records::FailedUpdate& f : x.failed_updates)
      r.failed_updates.push_back({f.task, fmt::format("axis {}: {}", name, f.reason)});
    for (const records::UpdateWarning& w : x.warnings)
      r.warnings.push_back({w.task, w.method, fmt::format("axis {}: {}", name, w.warning)});
    for (const std::string& p : x.problems)
      r.problems.push_back(fmt::format("axis {}: {}", name, p));
    finals.push_back(&x.final_theta);
  }
  if (r.converged_after && *r.converged_after < 0) r.converged_after.reset();
  r.outcome = fmt::format("{} axes: {}", axes.size(), fmt::join(outcomes, "; "));
  r.final_theta = stack(finals, c);
  r.final_theta_hex = hex_doubles(r.final_theta);
  r.theta0.assign(c.theta0.data(), c.theta0.data() + c.theta0.size());
  r.relative_error.clear();
  for (std::size_t i = 0; i < r.theta0.size() && i < r.final_theta.size(); ++i)
    r.relative_error.push_back(std::abs(r.final_theta[i] - r.theta0[i]) / std::abs(r.theta0[i]));

  r.tasks.clear();
  for (const records::SessionTask& t0 : axes[0].tasks) {
    const std::vector<const records::SessionTask*> of = task_of_axes(axes, t0.task);
    if (std::any_of(of.begin(), of.end(), [](const records::SessionTask* a) { return !a; })) {
      r.problems.push_back(fmt::format("task {}: not logged on every axis", t0.task));
      continue;
    }
    r.tasks.push_back(stacked_task(of, c));
  }

  r.axes.emplace();
  for (std::size_t a = 0; a < axes.size(); ++a) {
    records::SessionAxis axis;
    axis.name = c.axis_names[a];
    for (Eigen::Index i : c.axis_parameters[a])
      axis.theta_names.push_back(c.theta_names.at(static_cast<std::size_t>(i)));
    axis.final_theta = axes[a].final_theta;
    axis.overruns.emplace();
    for (const records::SessionTask& t : axes[a].tasks) {
      axis.rms_e.push_back(task_rms(t));
      axis.overruns->push_back(t.end.overruns);
    }
    axis.lambda = c.lambda[a];
    r.axes->push_back(std::move(axis));
  }
  return r;
}

}  // namespace ffrig::lab
