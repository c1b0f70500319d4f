// ffrig-session on a multi-axis config: the transcript and session.json (mimo_transcript.hpp).
#include "mimo_transcript.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>

#include "ffrig/errors.hpp"
#include "ffrig/mimo_guard.hpp"
#include "ffrig/mimo_session.hpp"
#include "relative_error.hpp"
#include "stop_lines.hpp"

namespace ffrig {
namespace {

// "[v[x,x] = 40, a[x,x] = 22, ...]": theta by name.
std::string named(const Eigen::VectorXd& v, const std::vector<std::string>& names,
                  const char* f = "{:.9g}") {
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < v.size(); ++i)
    parts.push_back(fmt::format("{} = {}", names[static_cast<std::size_t>(i)],
                                fmt::format(fmt::runtime(f), v[i])));
  return fmt::format("[{}]", fmt::join(parts, ", "));
}

std::string hex(const Eigen::VectorXd& v) {
  std::vector<std::string> parts;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a", v[i]);
    parts.push_back(buf);
  }
  return fmt::format("{}", fmt::join(parts, " "));
}

std::vector<double> std_vector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

records::SessionTask task_record(const MimoTaskOutcome& t, const RigConfig& c) {
  records::SessionTask r;
  r.task = t.task;
  r.theta = std_vector(t.theta);
  r.theta_hex = hex(t.theta);
  r.end.status = 0;  // STATUS_COMPLETE: in-process, every sample is closed
  r.end.usable = true;
  r.end.samples = r.end.samples_closed = static_cast<std::int64_t>(c.samples);
  double sum = 0.0;  // the task's rms(e) over every axis's samples
  for (const ErrorStats& e : t.error) sum += e.rms * e.rms;
  r.end.error_rms = std::sqrt(sum / static_cast<double>(t.error.size()));
  r.end.duration_s = static_cast<double>(c.samples) * c.Ts;
  for (const UpdateDecision& d : t.decisions) r.decisions.push_back({t.task, d.accepted, d.reason});
  r.theta_after = std_vector(t.theta_after);
  if (t.update) {
    const Update& u = t.update->update;
    records::SessionUpdate su;
    su.task = u.task;
    su.second_task = u.second_task;
    su.method = method_name(u.method);
    su.theta_prev = std_vector(u.theta_prev);
    su.theta_next = std_vector(u.theta_next);
    su.delta = std_vector(u.delta);
    su.std = std_vector(u.std);
    for (Eigen::Index i = 0; i < u.ci95_low.size(); ++i)
      su.ci95.push_back({u.ci95_low[i], u.ci95_high[i]});
    su.cond = u.condition_number;
    su.residual_rms = u.residual_rms;
    su.samples = u.samples;
    su.bootstrap_steps = u.bootstrap_steps;
    su.warnings = u.warnings;
    r.update = su;
  }
  return r;
}

void write_file(const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw ConfigError("--session-json " + path + ": cannot write it");
  const bool ok = std::fputs(text.c_str(), f) >= 0;
  if (std::fclose(f) != 0 || !ok) throw ConfigError("--session-json " + path + ": cannot write it");
}

}  // namespace

int run_mimo_transcript(const RigConfig& config, const std::string& config_path,
                        const std::string& session_json) {
  MimoSession session(config);
  const MimoConfig& m = *config.mimo;
  const std::vector<std::string>& names = session.names();
  const std::size_t n = m.size();
  fmt::print("ffrig session: method {}, {} tasks of {} samples, seed {}, config {}\n",
             method_name(config.estimator.method), config.tasks, config.samples, config.seed,
             config_path);
  std::vector<std::string> axes, entries;
  for (const AxisConfig& a : m.axes)
    axes.push_back(fmt::format("{} (lambda {:.3e} m)", a.name, a.lambda));
  for (const CffEntry& e : session.model().cff.entries())
    entries.push_back(fmt::format("{} <- {}", m.axes[e.row].name, m.axes[e.col].name));
  fmt::print("axes: {}; Cff entries (drive <- reference): {}{}\n", fmt::join(axes, ", "),
             fmt::join(entries, ", "),
             m.coupling ? "" : " (coupling = false: the stage's coupling entries not tuned)");
  if (session.theta0().size()) fmt::print("theta0 (true) = {}\n", named(session.theta0(), names));

  records::SessionRecord record;
  record.axes.emplace();
  for (std::size_t a = 0; a < n; ++a) {
    records::SessionAxis axis;
    axis.name = m.axes[a].name;
    axis.lambda = m.axes[a].lambda;
    for (Eigen::Index i : axis_parameters(session.model().cff, a))
      axis.theta_names.push_back(names[static_cast<std::size_t>(i)]);
    record.axes->push_back(axis);
  }
  std::optional<Update> last_update;
  for (std::int64_t j = 0; j < config.tasks; ++j) {
    const MimoTaskOutcome t = session.run_next_task();
    fmt::print("task {:3d}  theta = {}\n", t.task, named(t.theta, names));
    for (std::size_t a = 0; a < n; ++a) {
      fmt::print(
          "          {}: rms(e) = {:.3e} m  max|e| = {:.3e} m  lambda = {:.3e} m  "
          "rms(e)/lambda = {:.3f}\n",
          m.axes[a].name, t.error[a].rms, t.error[a].max_abs, m.axes[a].lambda,
          t.error[a].rms / m.axes[a].lambda);
      (*record.axes)[a].rms_e.push_back(t.error[a].rms);
    }
    record.tasks.push_back(task_record(t, config));
    if (!t.update_due) {
      fmt::print("          (m2: first task of a pair; update after the next task)\n");
      continue;
    }
    if (!t.update) {
      fmt::print("          no update: {}\n", t.estimator_error);
      record.failed_updates.push_back({t.task, t.estimator_error});
      continue;
    }
    const Update& u = t.update->update;
    last_update = u;
    fmt::print("          update: theta_next = {}\n", named(u.theta_next, names));
    fmt::print("                  std = {}  cond = {:.3g}  steps = {}\n",
               named(u.std, names, "{:.2e}"), u.condition_number, u.bootstrap_steps);
    std::vector<std::string> lambdas;
    for (std::size_t a = 0; a < n; ++a)
      lambdas.push_back(fmt::format("{} {:.3e} m", m.axes[a].name, t.update->lambda_hat[a]));
    fmt::print("                  lambda_hat = {}\n", fmt::join(lambdas, ", "));
    for (const std::string& w : u.warnings) {
      fmt::print("          warning: {}\n", w);
      record.warnings.push_back({t.task, method_name(u.method), w});
    }
    for (std::size_t a = 0; a < n; ++a) {
      const UpdateDecision& d = t.decisions[a];
      fmt::print("          {}: {}\n", m.axes[a].name,
                 d.accepted     ? std::string("applied")
                 : t.theta_kept ? "not applied: " + d.reason
                                : "rejected: " + d.reason);
    }
    if (t.applied())
      ++record.updates_applied;
    else
      ++record.updates_refused;
    print_stop_lines(t.wald, t.converged, t.session_ends, t.task, config.stop);
    if (t.session_ends) {
      record.stop_reason = fmt::format("converged after task {} (stop = \"end\")", t.task);
      break;
    }
  }
  const Eigen::VectorXd& theta = session.theta();
  if (session.theta0().size()) {
    const Eigen::VectorXd rel = (theta - session.theta0()).cwiseQuotient(session.theta0());
    const std::vector<std::string> texts = relative_error_texts(theta, session.theta0());
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < texts.size(); ++i)
      parts.push_back(fmt::format("{} = {}", names[i], texts[i]));
    fmt::print("final theta = {}\n  relative error vs theta0 = [{}]\n", named(theta, names),
               fmt::join(parts, ", "));
    record.relative_error = std_vector(rel);
  } else {
    fmt::print("final theta = {}\n", named(theta, names));
  }
  std::vector<std::string> last;
  bool within = true;
  for (std::size_t a = 0; a < n; ++a) {
    const double ratio = (*record.axes)[a].rms_e.back() / m.axes[a].lambda;
    within = within && ratio <= 1.25;
    last.push_back(fmt::format("{} {:.3e} m = {:.3f} lambda", m.axes[a].name,
                               (*record.axes)[a].rms_e.back(), ratio));
  }
  fmt::print("last task's rms(e): {} ({})\n", fmt::join(last, ", "),
             within ? "every axis within 1.25 lambda" : "not every axis within 1.25 lambda");
  if (session.converged_after() >= 0)
    fmt::print("tuning converged after task {}\n", session.converged_after());
  else
    fmt::print("tuning did not converge (no statistically insignificant update at level {:g})\n",
               config.stop.level);

  if (!session_json.empty()) {
    for (std::size_t a = 0; a < n; ++a)
      for (Eigen::Index i : axis_parameters(session.model().cff, a))
        (*record.axes)[a].final_theta.push_back(theta[i]);
    record.outcome =
        fmt::format("in-process session of {} axes: {} tasks, {} updates applied, {}", n,
                    record.tasks.size(), record.updates_applied,
                    session.converged_after() >= 0
                        ? fmt::format("converged after task {}", session.converged_after())
                        : std::string("not converged"));
    record.tuned = record.updates_applied > 0;
    record.ok = true;
    record.complete = record.stop_reason.empty();
    record.session = "in-process";
    record.config = config_path;
    record.method = method_name(config.estimator.method);
    record.clock = "in-process";
    record.seed = static_cast<std::int64_t>(config.seed);
    record.theta_names = names;
    record.theta0 = std_vector(session.theta0());
    record.final_theta = std_vector(theta);
    record.final_theta_hex = hex(theta);
    if (last_update && session.theta0().size())
      record.theta0_in_last_ci95 =
          ((session.theta0() - last_update->ci95_low).array() >= 0).all() &&
          ((last_update->ci95_high - session.theta0()).array() >= 0).all();
    record.converged = session.converged_after() >= 0;
    if (record.converged) record.converged_after = session.converged_after();
    record.tasks_planned = config.tasks;
    write_file(session_json, records::session_text(record));
    fmt::print("session record written to {}\n", session_json);
  }
  return 0;
}

}  // namespace ffrig
