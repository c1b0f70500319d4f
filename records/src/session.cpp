#include "ffrig/records/session.hpp"

#include <fmt/format.h>

#include "field.hpp"

namespace ffrig::records {
namespace {

using detail::field;
using detail::nullable;
using detail::number;
using detail::number_or_nan;
using nlohmann::json;

json update_json(const SessionUpdate& u) {
  json ci95 = json::array();
  for (const auto& [low, high] : u.ci95) ci95.push_back({low, high});
  return {{"task", u.task},
          {"second_task", u.second_task},
          {"method", u.method},
          {"theta_prev", u.theta_prev},
          {"theta_next", u.theta_next},
          {"delta", u.delta},
          {"std", u.std},
          {"ci95", ci95},
          {"covariance", u.covariance},
          {"cond", u.cond},
          {"residual_rms", u.residual_rms},
          {"samples", u.samples},
          {"bootstrap_steps", u.bootstrap_steps},
          {"warnings", u.warnings}};
}

template <typename T>
json or_null(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}

json task_json(const SessionTask& t) {
  json j = to_json(t.end);  // the controller.json spelling
  if (!t.end.measured()) j["status"] = nullptr;
  j["task"] = t.task;
  j["theta"] = t.theta;
  j["theta_hex"] = t.theta_hex;
  if (!t.log) {
    j["log"] = j["log_error"] = j["rms_e"] = j["max_abs_e"] = nullptr;
  } else if (t.log->error) {
    j["log"] = t.log->file;
    j["log_error"] = *t.log->error;
    j["rms_e"] = j["max_abs_e"] = nullptr;
  } else {
    j["log"] = t.log->file;
    j["log_error"] = nullptr;
    j["rms_e"] = t.log->rms_e;
    j["max_abs_e"] = t.log->max_abs_e;
  }
  json decisions = json::array();
  for (const SessionDecision& d : t.decisions)
    decisions.push_back(
        {{"from_task", d.from_task}, {"accepted", d.accepted}, {"reason", d.reason}});
  j["decisions"] = decisions;
  j["theta_after"] = or_null(t.theta_after);
  if (t.update) j["update"] = update_json(*t.update);
  if (t.refusal) j["refusal"] = *t.refusal;
  return j;
}

std::vector<double> numbers(const json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw RecordError(fmt::format("{}: no \"{}\"", where, key));
  if (!it->is_array()) throw RecordError(fmt::format("{}: \"{}\" is no array", where, key));
  std::vector<double> v;
  for (const json& x : *it) v.push_back(number_or_nan(x, fmt::format("{}: \"{}\"", where, key)));
  return v;
}

SessionUpdate update_of(const json& j, const std::string& where) {
  SessionUpdate u;
  u.task = field<std::int64_t>(j, "task", where);
  u.second_task = field<std::int64_t>(j, "second_task", where);
  u.method = field<std::string>(j, "method", where);
  u.theta_prev = numbers(j, "theta_prev", where);
  u.theta_next = numbers(j, "theta_next", where);
  u.delta = numbers(j, "delta", where);
  u.std = numbers(j, "std", where);
  u.ci95 = field<std::vector<std::array<double, 2>>>(j, "ci95", where);
  if (j.contains("covariance"))  // a session.json written before it was kept has none
    u.covariance = field<std::vector<std::vector<double>>>(j, "covariance", where);
  u.cond = number(j, "cond", where);
  u.residual_rms = number(j, "residual_rms", where);
  u.samples = field<std::int64_t>(j, "samples", where);
  u.bootstrap_steps = field<std::int64_t>(j, "bootstrap_steps", where);
  u.warnings = field<std::vector<std::string>>(j, "warnings", where);
  return u;
}

SessionTask task_of(const json& j, const std::string& where) {
  if (!j.is_object()) throw RecordError(where + ": not an object");
  SessionTask t;
  t.task = field<std::int64_t>(j, "task", where);
  const std::string at = fmt::format("{} (task {})", where, t.task);
  t.theta = numbers(j, "theta", at);
  t.theta_hex = field<std::string>(j, "theta_hex", at);
  if (j.contains("status") && j["status"].is_null()) {  // no task end logged
    json no_end = j;
    no_end["status"] = ffrig_lcm::task_end_t::STATUS_NO_TASK_END;
    t.end = task_end_from_json(no_end, at);
  } else {
    t.end = task_end_from_json(j, at);
    if (!t.end.measured())
      throw RecordError(fmt::format("{}: \"status\" -1 (session.json says null)", at));
  }
  if (const auto file = nullable<std::string>(j, "log", at)) {
    TaskFileError f;
    f.file = *file;
    f.error = nullable<std::string>(j, "log_error", at);
    if (!f.error) {
      f.rms_e = number(j, "rms_e", at);
      f.max_abs_e = number(j, "max_abs_e", at);
    }
    t.log = f;
  }
  const auto decisions = j.find("decisions");
  if (decisions == j.end() || !decisions->is_array())
    throw RecordError(fmt::format("{}: no \"decisions\" array", at));
  for (const json& d : *decisions) {
    const std::string in = at + ": a decision";
    t.decisions.push_back({field<std::int64_t>(d, "from_task", in), field<bool>(d, "accepted", in),
                           field<std::string>(d, "reason", in)});
  }
  if (nullable<json>(j, "theta_after", at)) t.theta_after = numbers(j, "theta_after", at);
  if (j.contains("update")) t.update = update_of(j["update"], at + ": update");
  if (j.contains("refusal")) t.refusal = field<std::string>(j, "refusal", at);
  return t;
}

}  // namespace

json to_json(const SessionRecord& r) {
  json failed = json::array();
  for (const FailedUpdate& f : r.failed_updates)
    failed.push_back({{"task", f.task}, {"reason", f.reason}});
  json warnings = json::array();
  for (const UpdateWarning& w : r.warnings)
    warnings.push_back({{"task", w.task}, {"method", w.method}, {"warning", w.warning}});
  json tasks = json::array();
  for (const SessionTask& t : r.tasks) tasks.push_back(task_json(t));
  json j = {{"outcome", r.outcome},
            {"tuned", r.tuned},
            {"ok", r.ok},
            {"updates_failed", r.failed_updates.size()},
            {"failed_updates", failed},
            {"warnings_count", r.warnings.size()},
            {"warnings", warnings},
            {"frozen", r.frozen},
            {"evaluated", r.evaluated},
            {"evaluation_rms_e", or_null(r.evaluation_rms_e)},
            {"evaluation_max_abs_e", or_null(r.evaluation_max_abs_e)},
            {"updates_applied", r.updates_applied},
            {"updates_refused", r.updates_refused},
            {"complete", r.complete},
            {"stop_reason", r.stop_reason},
            {"session", r.session},
            {"config", r.config},
            {"method", or_null(r.method)},
            {"clock", or_null(r.clock)},
            {"seed", or_null(r.seed)},
            {"theta_names", r.theta_names},
            {"theta0", r.theta0},
            {"final_theta", r.final_theta},
            {"final_theta_hex", r.final_theta_hex},
            {"relative_error", r.relative_error},
            {"theta0_in_last_ci95", r.theta0_in_last_ci95},
            {"theta0_chi2", or_null(r.theta0_chi2)},
            {"theta0_in_last_region95", r.theta0_in_last_region95},
            {"converged", r.converged},
            {"converged_after", or_null(r.converged_after)},
            {"tasks_planned", or_null(r.tasks_planned)},
            {"tasks", tasks},
            {"problems", r.problems}};
  if (r.theta_units) j["theta_units"] = *r.theta_units;
  if (r.feedback) j["feedback"] = *r.feedback;
  if (r.evaluations) j["evaluations"] = *r.evaluations;
  if (r.axes) {
    json axes = json::array();
    for (const SessionAxis& a : *r.axes) {
      axes.push_back({{"name", a.name},
                      {"theta_names", a.theta_names},
                      {"final_theta", a.final_theta},
                      {"rms_e", a.rms_e},
                      {"lambda", a.lambda}});
      if (a.overruns) axes.back()["overruns"] = *a.overruns;
    }
    j["axes"] = axes;
  }
  return j;
}

std::string session_text(const SessionRecord& record) { return to_json(record).dump(1) + "\n"; }

SessionRecord parse_session(const std::string& text, const std::string& where) {
  const json j = detail::parse_object(text, where);
  SessionRecord r;
  r.outcome = field<std::string>(j, "outcome", where);
  r.tuned = field<bool>(j, "tuned", where);
  r.ok = field<bool>(j, "ok", where);
  const auto failed = field<json>(j, "failed_updates", where);
  if (!failed.is_array()) throw RecordError(where + ": \"failed_updates\" is no array");
  for (const json& f : failed)
    r.failed_updates.push_back({field<std::int64_t>(f, "task", where + ": a failed update"),
                                field<std::string>(f, "reason", where + ": a failed update")});
  if (field<std::int64_t>(j, "updates_failed", where) !=
      static_cast<std::int64_t>(r.failed_updates.size()))
    throw RecordError(where + ": \"updates_failed\" is not the count of \"failed_updates\"");
  const auto warnings = field<json>(j, "warnings", where);
  if (!warnings.is_array()) throw RecordError(where + ": \"warnings\" is no array");
  for (const json& w : warnings) {
    const std::string in = where + ": a warning";
    r.warnings.push_back({field<std::int64_t>(w, "task", in), field<std::string>(w, "method", in),
                          field<std::string>(w, "warning", in)});
  }
  if (field<std::int64_t>(j, "warnings_count", where) !=
      static_cast<std::int64_t>(r.warnings.size()))
    throw RecordError(where + ": \"warnings_count\" is not the count of \"warnings\"");
  r.frozen = field<bool>(j, "frozen", where);
  r.evaluated = field<bool>(j, "evaluated", where);
  r.evaluation_rms_e = nullable<double>(j, "evaluation_rms_e", where);
  r.evaluation_max_abs_e = nullable<double>(j, "evaluation_max_abs_e", where);
  r.updates_applied = field<std::int64_t>(j, "updates_applied", where);
  r.updates_refused = field<std::int64_t>(j, "updates_refused", where);
  r.complete = field<bool>(j, "complete", where);
  r.stop_reason = field<std::string>(j, "stop_reason", where);
  r.session = field<std::string>(j, "session", where);
  r.config = field<std::string>(j, "config", where);
  r.method = nullable<std::string>(j, "method", where);
  r.clock = nullable<std::string>(j, "clock", where);
  r.seed = nullable<std::int64_t>(j, "seed", where);
  r.theta_names = field<std::vector<std::string>>(j, "theta_names", where);
  if (j.contains("theta_units"))
    r.theta_units = field<std::vector<std::string>>(j, "theta_units", where);
  r.theta0 = numbers(j, "theta0", where);
  r.final_theta = numbers(j, "final_theta", where);
  r.final_theta_hex = field<std::string>(j, "final_theta_hex", where);
  r.relative_error = numbers(j, "relative_error", where);
  r.theta0_in_last_ci95 = field<bool>(j, "theta0_in_last_ci95", where);
  // Both absent from a session.json written before the joint region was reported.
  if (j.contains("theta0_chi2")) r.theta0_chi2 = nullable<double>(j, "theta0_chi2", where);
  if (j.contains("theta0_in_last_region95"))
    r.theta0_in_last_region95 = field<bool>(j, "theta0_in_last_region95", where);
  r.converged = field<bool>(j, "converged", where);
  r.converged_after = nullable<std::int64_t>(j, "converged_after", where);
  r.tasks_planned = nullable<std::int64_t>(j, "tasks_planned", where);
  const auto tasks = j.find("tasks");
  if (tasks == j.end() || !tasks->is_array())
    throw RecordError(fmt::format("{}: no \"tasks\" array", where));
  for (std::size_t i = 0; i < tasks->size(); ++i)
    r.tasks.push_back(task_of((*tasks)[i], fmt::format("{}: tasks[{}]", where, i)));
  r.problems = field<std::vector<std::string>>(j, "problems", where);
  if (j.contains("feedback")) r.feedback = j["feedback"];
  if (j.contains("evaluations")) r.evaluations = j["evaluations"];
  if (j.contains("axes")) {
    const json& axes = j["axes"];
    if (!axes.is_array()) throw RecordError(where + ": \"axes\" is no array");
    r.axes.emplace();
    for (std::size_t i = 0; i < axes.size(); ++i) {
      const std::string at = fmt::format("{}: axes[{}]", where, i);
      const json& a = axes[i];
      if (!a.is_object()) throw RecordError(at + ": not an object");
      r.axes->push_back({field<std::string>(a, "name", at),
                         field<std::vector<std::string>>(a, "theta_names", at),
                         numbers(a, "final_theta", at), numbers(a, "rms_e", at),
                         number(a, "lambda", at), std::nullopt});
      if (a.contains("overruns"))
        r.axes->back().overruns = field<std::vector<std::int64_t>>(a, "overruns", at);
    }
  }
  return r;
}

}  // namespace ffrig::records
