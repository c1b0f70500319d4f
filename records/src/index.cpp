#include "ffrig/records/index.hpp"

#include <fmt/format.h>

#include "field.hpp"

namespace ffrig::records {
using detail::field;
using nlohmann::json;

json to_json(const IndexEntry& e) {
  json t = {{"task", e.task},     {"file", e.file},       {"complete", e.complete},
            {"failed", e.failed}, {"problem", e.problem}, {"checksum_fnv1a64", e.checksum_fnv1a64},
            {"usable", e.usable}, {"reason", e.reason}};
  if (e.status)
    t["status"] = *e.status;
  else
    t["status"] = kNoTaskEnd;
  if (e.logged) {
    const LoggedTask& l = *e.logged;
    json ranges = json::array();
    for (const auto& [a, b] : l.missing_ranges) ranges.push_back({a, b});
    t.update(json{{"theta", l.theta},
                  {"samples", l.samples},
                  {"servo_samples", l.servo_samples},
                  {"missing", l.missing},
                  {"missing_ranges", ranges},
                  {"duplicates", l.duplicates},
                  {"exact_duplicates", l.exact_duplicates},
                  {"repaired", l.repaired},
                  {"repair_requests", l.repair_requests},
                  {"events", l.events},
                  {"tuner_accepts", l.tuner_accepts}});
  }
  return t;
}

json to_json(const SessionIndex& index) {
  json tasks = json::array();
  for (const IndexEntry& e : index.tasks) tasks.push_back(to_json(e));
  return {{"dir", index.dir}, {"config", index.config}, {"tasks", tasks}};
}

std::string index_text(const SessionIndex& index) { return to_json(index).dump(2) + "\n"; }

IndexEntry parse_index_entry(const json& j, const std::string& where) {
  if (!j.is_object()) throw RecordError(fmt::format("{}: not an object", where));
  IndexEntry e;
  e.task = field<std::int64_t>(j, "task", where);
  const std::string at = fmt::format("{} (task {})", where, e.task);
  e.file = field<std::string>(j, "file", at);
  e.complete = field<bool>(j, "complete", at);
  e.failed = field<bool>(j, "failed", at);
  e.problem = field<std::string>(j, "problem", at);
  e.checksum_fnv1a64 = field<std::string>(j, "checksum_fnv1a64", at);
  e.usable = field<bool>(j, "usable", at);
  e.reason = field<std::string>(j, "reason", at);
  const auto status = j.find("status");
  if (status == j.end()) throw RecordError(fmt::format("{}: no \"status\"", at));
  if (status->is_number_integer()) {
    const auto s = status->get<std::int64_t>();
    if (s < -128 || s > 127) throw RecordError(fmt::format("{}: \"status\" {} is no int8", at, s));
    e.status = static_cast<std::int8_t>(s);
  } else if (*status != kNoTaskEnd) {
    throw RecordError(fmt::format("{}: \"status\" is {}, not a number or \"{}\"", at,
                                  status->dump(), kNoTaskEnd));
  }
  // An entry of a task the logger saw start has all of LoggedTask; one adopted from a .part
  // file none (theta is the sign).
  if (!j.contains("theta")) return e;
  LoggedTask l;
  l.theta = field<std::vector<double>>(j, "theta", at);
  l.samples = field<std::int64_t>(j, "samples", at);
  l.servo_samples = field<std::int64_t>(j, "servo_samples", at);
  l.missing = field<std::int64_t>(j, "missing", at);
  l.missing_ranges =
      field<std::vector<std::pair<std::int64_t, std::int64_t>>>(j, "missing_ranges", at);
  l.duplicates = field<std::int64_t>(j, "duplicates", at);
  l.exact_duplicates = field<std::int64_t>(j, "exact_duplicates", at);
  l.repaired = field<std::int64_t>(j, "repaired", at);
  l.repair_requests = field<std::int64_t>(j, "repair_requests", at);
  l.events = field<std::int64_t>(j, "events", at);
  l.tuner_accepts = field<bool>(j, "tuner_accepts", at);
  e.logged = std::move(l);
  return e;
}

SessionIndex parse_index(const std::string& text, const std::string& where) {
  const json j = detail::parse_object(text, where);
  SessionIndex index;
  index.dir = field<std::string>(j, "dir", where);
  index.config = field<std::string>(j, "config", where);
  const auto tasks = j.find("tasks");
  if (tasks == j.end() || !tasks->is_array())
    throw RecordError(fmt::format("{}: no \"tasks\" array", where));
  for (std::size_t i = 0; i < tasks->size(); ++i)
    index.tasks.push_back(parse_index_entry((*tasks)[i], fmt::format("{}: tasks[{}]", where, i)));
  return index;
}

}  // namespace ffrig::records
