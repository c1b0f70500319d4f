#include "session_summary.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ffrig/errors.hpp"
#include "ffrig/regular_file.hpp"

namespace ffrig::rig {

std::string hex_list(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{:a}", i ? " " : "", v[i]);
  return s;
}

UpdateCounts SessionSummary::updates() const {
  UpdateCounts n;
  for (const TaskRecord& t : tasks)
    for (const SummaryDecision& d : t.decisions) ++(d.accepted ? n.applied : n.refused);
  return n;
}

void SessionSummary::record_decision(std::int64_t for_task, const SummaryDecision& d,
                                     const std::vector<double>& theta_now) {
  if (tasks.empty() || tasks.back().task != for_task) return;
  tasks.back().decisions.push_back(d);
  tasks.back().theta_after = theta_now;
}

// A decision under its members' names (controller.schema.json's keys).
void to_json(nlohmann::json& j, const SummaryDecision& d) {
  j = {{"from_task", d.from_task}, {"accepted", d.accepted}, {"reason", d.reason}};
  if (d.latency_ms) j["latency_ms"] = *d.latency_ms;
}
void from_json(const nlohmann::json& j, SummaryDecision& d) {
  d.from_task = j.at("from_task").get<std::int64_t>();
  d.accepted = j.at("accepted").get<bool>();
  d.reason = j.at("reason").get<std::string>();
  if (j.contains("latency_ms")) d.latency_ms = j.at("latency_ms").get<double>();
}

namespace {

nlohmann::json task_json(const TaskRecord& t) {
  nlohmann::json j = records::to_json(t.end);
  j["task"] = t.task;
  j["theta"] = t.theta;
  if (t.end.measured()) {
    j["theta_hex"] = hex_list(t.theta);
    j["latency_p999_us"] = t.latency_p999_us;
    j["behind_max_us"] = t.behind_max_us;
  }
  if (!t.decisions.empty()) {
    j["decisions"] = t.decisions;
    j["theta_after"] = t.theta_after;
    j["theta_after_hex"] = hex_list(t.theta_after);
  }
  if (t.repairs_sent) j["repairs_sent"] = *t.repairs_sent;
  if (t.task_file_complete) j["task_file_complete"] = *t.task_file_complete;
  return j;
}

// The reader of task_json: what an earlier controller of the same session wrote.
TaskRecord task_of(const nlohmann::json& j) {
  TaskRecord t;
  t.task = j.at("task").get<std::int64_t>();
  t.theta = j.at("theta").get<std::vector<double>>();
  t.end = records::task_end_from_json(j, fmt::format("task {}", t.task));
  if (t.end.measured()) {
    t.latency_p999_us = j.at("latency_p999_us").get<double>();
    t.behind_max_us = j.at("behind_max_us").get<double>();
  }
  if (j.contains("decisions")) {
    t.decisions = j.at("decisions").get<std::vector<SummaryDecision>>();
    t.theta_after = j.at("theta_after").get<std::vector<double>>();
  }
  if (j.contains("repairs_sent")) t.repairs_sent = j.at("repairs_sent").get<std::int64_t>();
  if (j.contains("task_file_complete"))
    t.task_file_complete = j.at("task_file_complete").get<bool>();
  return t;
}

}  // namespace

nlohmann::json to_json(const SessionSummary& s) {
  const UpdateCounts updates = s.updates();
  nlohmann::json tasks = nlohmann::json::array();
  for (const TaskRecord& t : s.tasks) tasks.push_back(task_json(t));
  return {{"complete", s.complete},
          {"finished", s.finished},
          {"tasks_run", s.tasks.size()},
          {"updates_applied", updates.applied},
          {"updates_refused", updates.refused},
          {"next_task", s.next_task},
          {"repairs_sent", s.repairs_sent},
          {"method", s.method},
          {"clock", s.clock},
          {"seed", s.seed},
          {"tasks", tasks},
          {"final_theta", s.final_theta},
          {"final_theta_hex", hex_list(s.final_theta)},
          {"converged_after", s.converged_after},
          {"frozen", s.frozen}};
}

void write_summary(const std::string& path, const SessionSummary& s) {
  if (path.empty()) return;
  const nlohmann::json j = to_json(s);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    out.flush();
    if (!out) {
      fmt::print(stderr, "ffrig-controller: cannot write the summary {}\n", tmp);
      return;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    fmt::print(stderr, "ffrig-controller: cannot write the summary {}: {}\n", path,
               std::strerror(errno));
}

std::optional<UnfinishedSession> read_unfinished_session(const std::string& path,
                                                         std::size_t n_theta) {
  if (path.empty()) return std::nullopt;
  if (!std::filesystem::exists(path)) return std::nullopt;  // a new session
  nlohmann::json j;
  try {
    // regular_file.hpp: a FIFO or folder there is named, not waited on or read as huge.
    j = nlohmann::json::parse(read_regular_file(path, std::int64_t{1} << 30));
  } catch (const std::exception& e) {
    throw ProtocolError(
        fmt::format("{}: cannot resume the session from it: {}; move it away to "
                    "start a new session",
                    path, e.what()));
  }
  if (j.value("finished", true)) return std::nullopt;  // a finished session: a new one replaces it
  try {
    UnfinishedSession u;
    u.next_task = j.at("next_task").get<std::int64_t>();
    std::istringstream words(j.at("final_theta_hex").get<std::string>());
    for (std::string w; words >> w;) u.theta.push_back(std::strtod(w.c_str(), nullptr));
    if (u.theta.size() != n_theta)
      throw ProtocolError(
          fmt::format("final_theta_hex holds {} values, the basis {}", u.theta.size(), n_theta));
    for (const auto& t : j.at("tasks")) u.tasks.push_back(task_of(t));
    u.repairs_sent = j.value("repairs_sent", std::int64_t{0});
    return u;
  } catch (const ProtocolError&) {
    throw;
  } catch (const std::exception& e) {
    throw ProtocolError(fmt::format("{}: cannot resume the session from it: {}", path, e.what()));
  }
}

}  // namespace ffrig::rig
