#include "ffrig/import/session_mcap.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <vector>

#include "ffrig/import/mcap_writer.hpp"
#include "ffrig/import/recording.hpp"
#include "ffrig/lab/session_log.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::import {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// A topic's JSON Schema from its fields (name, type); every field is required. A "number" may
// be null: nlohmann writes a non-finite double (a NaN condition number) as null.
Json object_schema(const std::string& title, const std::string& description,
                   const std::vector<std::pair<const char*, const char*>>& fields) {
  Json properties = Json::object(), required = Json::array();
  for (const auto& [name, type] : fields) {
    const std::string t = type;
    Json p;
    if (t == "number")
      p = {{"type", Json::array({"number", "null"})}};
    else if (t == "number[]")
      p = {{"type", "array"}, {"items", {{"type", Json::array({"number", "null"})}}}};
    else if (t == "string[]")
      p = {{"type", "array"}, {"items", {{"type", "string"}}}};
    else
      p = {{"type", t}};
    properties[name] = p;
    required.push_back(name);
  }
  return {{"$schema", "http://json-schema.org/draft-07/schema#"},
          {"title", title},
          {"description", description},
          {"type", "object"},
          {"properties", properties},
          {"required", required}};
}

// Foxglove's well-known log message (its Log panel lists these; the schema name selects it):
// the decisions, the tuner's refusals and the unusable tasks, as lines of text.
Json foxglove_log_schema() {
  const Json count = {{"type", "integer"}, {"minimum", 0}};
  return {{"$schema", "http://json-schema.org/draft-07/schema#"},
          {"title", "foxglove.Log"},
          {"description",
           "A log line: level 2 info (an update applied), 3 warning (an update refused, a task "
           "the tuner refused or the controller marked unusable)"},
          {"type", "object"},
          {"properties",
           {{"timestamp",
             {{"type", "object"},
              {"properties",
               {{"sec", count},
                {"nsec", {{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}},
              {"required", {"sec", "nsec"}}}},
            {"level", {{"type", "integer"}, {"enum", {0, 1, 2, 3, 4, 5}}}},
            {"message", {{"type", "string"}}},
            {"name", {{"type", "string"}}},
            {"file", {{"type", "string"}}},
            {"line", count}}},
          {"required", {"timestamp", "level", "message", "name", "file", "line"}}};
}

enum LogLevel { kInfo = 2, kWarning = 3 };

Json log_line(std::uint64_t time_ns, LogLevel level, const std::string& message,
              const std::string& process) {
  return {{"timestamp", {{"sec", time_ns / 1000000000u}, {"nsec", time_ns % 1000000000u}}},
          {"level", static_cast<int>(level)},
          {"message", message},
          {"name", process},
          {"file", ""},
          {"line", 0}};
}

struct Topic {
  const char* topic;
  const char* schema_name;
  Json schema;
};

std::vector<Topic> topics() {
  return {
      {"/ffrig/theta", "ffrig.ThetaUpdate",
       object_schema("ffrig.ThetaUpdate",
                     "The tuner's update from a task: theta_next = theta_prev + delta, its 95 % "
                     "interval [ci95_low, ci95_high] and std (units of the basis, per name)",
                     {{"task", "integer"},
                      {"second_task", "integer"},
                      {"method", "string"},
                      {"names", "string[]"},
                      {"theta_prev", "number[]"},
                      {"theta_next", "number[]"},
                      {"delta", "number[]"},
                      {"std", "number[]"},
                      {"ci95_low", "number[]"},
                      {"ci95_high", "number[]"},
                      {"condition_number", "number"},
                      {"residual_rms", "number"},
                      {"samples", "integer"},
                      {"bootstrap_steps", "integer"},
                      {"bootstrap_converged", "boolean"},
                      {"warnings", "string[]"}})},
      {"/ffrig/decision", "ffrig.ThetaDecision",
       object_schema("ffrig.ThetaDecision",
                     "The controller's decision on an update (or a missing one): theta is what the "
                     "next task runs with",
                     {{"task", "integer"},
                      {"for_task", "integer"},
                      {"accepted", "boolean"},
                      {"reason", "string"},
                      {"theta", "number[]"}})},
      {"/ffrig/refusal", "ffrig.TunerRefusal",
       object_schema("ffrig.TunerRefusal", "A task the tuner could not compute an update from",
                     {{"task", "integer"}, {"source", "string"}, {"reason", "string"}})},
      {"/ffrig/task", "ffrig.TaskEnd",
       object_schema("ffrig.TaskEnd",
                     "A task's end as the controller reported it: theta it ran with, rms(e) [m], "
                     "the loop's counters",
                     {{"task", "integer"},
                      {"names", "string[]"},
                      {"theta", "number[]"},
                      {"samples", "integer"},
                      {"samples_closed", "integer"},
                      {"status", "integer"},
                      {"usable", "boolean"},
                      {"reason", "string"},
                      {"error_rms", "number"},
                      {"overruns", "integer"},
                      {"resends", "integer"},
                      {"stale_y", "integer"},
                      {"latency_p50_us", "number"},
                      {"latency_p99_us", "number"},
                      {"latency_max_us", "number"},
                      {"duration_s", "number"}})},
      {"/ffrig/servo", "ffrig.ServoSample",
       object_schema("ffrig.ServoSample",
                     "One servo sample: t = k Ts [s], r, y, e [m], u, u_ff, u_fb [N], late (y(k) "
                     "after the next tick was due)",
                     {{"task", "integer"},
                      {"k", "integer"},
                      {"t", "number"},
                      {"r", "number"},
                      {"y", "number"},
                      {"e", "number"},
                      {"u", "number"},
                      {"u_ff", "number"},
                      {"u_fb", "number"},
                      {"late", "boolean"}})},
      {"/ffrig/log", "foxglove.Log", foxglove_log_schema()},
      {"/ffrig/heartbeat", "ffrig.Heartbeat",
       object_schema("ffrig.Heartbeat",
                     "A process's heartbeat: state_code 0 starting, 1 ready, 2 running, 3 session "
                     "done, 4 session stopped, 5 failed, 6 stopped",
                     {{"process", "string"},
                      {"pid", "integer"},
                      {"seq", "integer"},
                      {"state", "string"},
                      {"state_code", "integer"},
                      {"task", "integer"},
                      {"received", "integer"},
                      {"decode_errors", "integer"},
                      {"lost", "integer"},
                      {"last_error", "string"}})},
  };
}

// [us] -> [ns]; a time before the epoch or past what nanoseconds in 64 bits hold is refused.
std::uint64_t log_time_ns(std::int64_t utime, const std::string& what) {
  constexpr std::int64_t kMaxUs = std::numeric_limits<std::int64_t>::max() / 1000;
  if (utime < 0 || utime > kMaxUs)
    throw ImportError(
        fmt::format("{}: utime {} us is not a time an MCAP file can hold", what, utime));
  return static_cast<std::uint64_t>(utime) * 1000u;
}

struct Message {
  std::uint64_t time;
  std::uint16_t channel;
  std::string json;
};

// What the strict reader does not keep of a task's samples: when each was closed (its utime,
// the MCAP log time) and whether it was late. The file was read strictly before (every event
// authentic, every k present once or as exact copies), so the first copy of each k is the one.
struct SampleTimes {
  std::vector<std::int64_t> utime;
  std::vector<std::int8_t> late;
};

SampleTimes sample_times(const std::string& path, std::size_t n, const rig::MessageBounds& bounds,
                         const rig::AuthSettings& auth) {
  SampleTimes t{std::vector<std::int64_t>(n, -1), std::vector<std::int8_t>(n, 0)};
  std::optional<rig::LogVerifier> verifier;
  if (auth.key) verifier.emplace(*auth.key, auth.session);
  ffrig_lcm::servo_block_t block{};
  ffrig_lcm::servo_sample_t sample{};
  auto keep = [&](const ffrig_lcm::servo_sample_t& s) {
    if (s.k < 0 || static_cast<std::size_t>(s.k) >= n) return;  // the strict reader refused these
    const auto k = static_cast<std::size_t>(s.k);
    if (t.utime[k] < 0) t.utime[k] = s.utime, t.late[k] = s.late;
  };
  for (const rig::LogEvent& e : rig::read_log_file(path)) {
    const bool is_block = e.channel == rig::channel::kServoBlock;
    if (!is_block && e.channel != rig::channel::kServo) continue;
    std::size_t size = e.data.size();
    std::string why;
    if (verifier) {
      const long payload = verifier->check(e.channel, e.data, why);
      if (payload < 0)
        throw ImportError(
            fmt::format("{}: event {} at offset {}: {}", path, e.eventnum, e.offset, why));
      size = static_cast<std::size_t>(payload);
    }
    const bool ok =
        is_block ? rig::decode_bounded(block, e.data.data(), size, bounds, e.channel.c_str(), why)
                 : rig::decode_bounded(sample, e.data.data(), size, bounds, e.channel.c_str(), why);
    if (!ok)
      throw ImportError(
          fmt::format("{}: event {} at offset {}: {}", path, e.eventnum, e.offset, why));
    if (is_block)
      for (int i = 0; i < std::clamp<int>(block.n, 0, ffrig_lcm::servo_block_t::CAPACITY); ++i)
        keep(block.samples[i]);
    else
      keep(sample);
  }
  for (std::size_t k = 0; k < n; ++k)
    if (t.utime[k] < 0) throw ImportError(fmt::format("{}: sample k = {} has no time", path, k));
  return t;
}

Json theta_json(const ffrig_lcm::theta_update_t& u, const std::vector<std::string>& names) {
  return {{"task", u.task},
          {"second_task", u.second_task},
          {"method", u.method},
          {"names", names},
          {"theta_prev", u.theta_prev},
          {"theta_next", u.theta_next},
          {"delta", u.delta},
          {"std", u.std},
          {"ci95_low", u.ci95_low},
          {"ci95_high", u.ci95_high},
          {"condition_number", u.condition_number},
          {"residual_rms", u.residual_rms},
          {"samples", u.samples},
          {"bootstrap_steps", u.bootstrap_steps},
          {"bootstrap_converged", u.bootstrap_converged != 0},
          {"warnings", u.warnings}};
}

Json task_end_json(const ffrig_lcm::task_end_t& m, const std::vector<std::string>& names) {
  return {{"task", m.task},
          {"names", names},
          {"theta", m.theta},
          {"samples", m.samples},
          {"samples_closed", m.samples_closed},
          {"status", m.status},
          {"usable", m.usable != 0},
          {"reason", m.reason},
          {"error_rms", m.error_rms},
          {"overruns", m.overruns},
          {"resends", m.resends},
          {"stale_y", m.stale_y},
          {"latency_p50_us", m.latency_p50_us},
          {"latency_p99_us", m.latency_p99_us},
          {"latency_max_us", m.latency_max_us},
          {"duration_s", m.duration_s}};
}

Json heartbeat_json(const ffrig_lcm::heartbeat_t& h) {
  return {{"process", h.process},
          {"pid", h.pid},
          {"seq", h.seq},
          {"state", h.state},
          {"state_code", h.state_code},
          {"task", h.task},
          {"received", h.received},
          {"decode_errors", h.decode_errors},
          {"lost", h.lost},
          {"last_error", h.last_error}};
}

// The session-wide messages (everything but the servo samples), in time order.
std::vector<Message> session_messages(const lab::SessionMessages& log,
                                      const std::vector<std::string>& names,
                                      const std::map<std::string, std::uint16_t>& channel) {
  std::vector<Message> out;
  auto add = [&](const char* topic, std::int64_t utime, const std::string& what, const Json& j) {
    out.push_back({log_time_ns(utime, what), channel.at(topic), j.dump()});
  };
  auto log_line_at = [&](std::int64_t utime, const std::string& what, LogLevel level,
                         const std::string& message, const char* process) {
    const std::uint64_t t = log_time_ns(utime, what);
    out.push_back({t, channel.at("/ffrig/log"), log_line(t, level, message, process).dump()});
  };
  for (const auto& [task, u] : log.updates)
    add("/ffrig/theta", u.utime, fmt::format("the update of task {}", task), theta_json(u, names));
  for (const ffrig_lcm::theta_decision_t& d : log.decisions)
    add("/ffrig/decision", d.utime, fmt::format("the decision for task {}", d.for_task),
        Json{{"task", d.task},
             {"for_task", d.for_task},
             {"accepted", d.accepted != 0},
             {"reason", d.reason},
             {"theta", d.theta}});
  for (const ffrig_lcm::theta_decision_t& d : log.decisions)
    log_line_at(
        d.utime, fmt::format("the decision for task {}", d.for_task), d.accepted ? kInfo : kWarning,
        d.accepted ? fmt::format("after task {}: the update of task {} applied, theta = [{}]",
                                 d.for_task, d.task, fmt::join(d.theta, ", "))
                   : fmt::format("after task {}: no update applied ({}), theta = [{}]", d.for_task,
                                 d.reason, fmt::join(d.theta, ", ")),
        "ffrig-controller");
  for (const auto& [task, r] : log.refusals)
    log_line_at(r.utime, fmt::format("the refusal of task {}", task), kWarning,
                fmt::format("task {} refused by the tuner: {}", task, r.reason), "ffrig-tuner");
  for (const auto& [task, m] : log.ends)
    if (!m.usable)
      log_line_at(m.utime, fmt::format("the end of task {}", task), kWarning,
                  fmt::format("task {} is not usable: {}", task, m.reason), "ffrig-controller");
  for (const auto& [task, r] : log.refusals)
    add("/ffrig/refusal", r.utime, fmt::format("the refusal of task {}", task),
        Json{{"task", r.task}, {"source", r.source}, {"reason", r.reason}});
  for (const auto& [task, m] : log.ends)
    add("/ffrig/task", m.utime, fmt::format("the end of task {}", task), task_end_json(m, names));
  for (const ffrig_lcm::heartbeat_t& h : log.heartbeats)
    add("/ffrig/heartbeat", h.utime, fmt::format("a heartbeat of {} (seq {})", h.process, h.seq),
        heartbeat_json(h));
  std::stable_sort(out.begin(), out.end(),
                   [](const Message& a, const Message& b) { return a.time < b.time; });
  return out;
}

// Every task's servo samples, one task at a time (a task's samples are its own chunks).
void write_servo(McapWriter& w, std::uint16_t channel, const lab::SessionMessages& log,
                 const std::string& folder, const rig::LoadedConfig& config,
                 const rig::AuthSettings& auth) {
  const rig::MessageBounds& bounds = config.process.lcm.bounds;
  std::set<std::int64_t> ids;
  for (const auto& [id, m] : log.starts) ids.insert(id);
  for (const auto& [id, m] : log.ends) ids.insert(id);
  for (std::int64_t id : ids) {
    const std::string file = lab::task_file_of(log, id, folder);
    if (file.empty())
      throw ImportError(
          fmt::format("{}: task {}: no task file was announced or is in the folder", folder, id));
    rig::TaskWithInputSplit task;
    try {
      task = rig::read_task_file_with_input_split(file, config.rig, bounds, &auth);
    } catch (const Error& e) {
      throw ImportError(e.what());  // names the file and what is wrong
    }
    const TaskData& d = task.data;
    const SampleTimes times = sample_times(file, d.samples(), bounds, auth);
    for (std::size_t k = 0; k < d.samples(); ++k)
      w.write(channel, log_time_ns(times.utime[k], fmt::format("{}: sample k = {}", file, k)),
              Json{{"task", d.task},
                   {"k", k},
                   {"t", static_cast<double>(k) * config.rig.Ts},
                   {"r", d.r[k]},
                   {"y", d.y[k]},
                   {"e", d.e[k]},
                   {"u", d.u[k]},
                   {"u_ff", task.u_ff[k]},
                   {"u_fb", task.u_fb[k]},
                   {"late", times.late[k] != 0}}
                  .dump());
    w.flush_chunk();
  }
}

}  // namespace

TopicCounts export_session_mcap(const std::string& folder, const rig::LoadedConfig& config,
                                const rig::AuthSettings& auth, const std::string& out) {
  const std::string log_path = (fs::path(folder) / "session.lcmlog").string();
  if (!fs::exists(log_path))
    throw ImportError(fmt::format("{}: no session.lcmlog: not a session folder", folder));
  lab::SessionMessages log;
  try {
    log = lab::read_session_log(log_path, config.process.lcm.bounds, &auth);
  } catch (const Error& e) {
    throw ImportError(e.what());  // names the file and the byte offset
  }
  for (const std::string& p : log.problems)
    fmt::print(stderr, "ffrig-export: warning: {}; left out of the MCAP file\n", p);

  const std::string partial = out + ".partial";
  TopicCounts counts;
  try {
    McapWriter w(partial, "ffrig-export");
    std::map<std::string, std::uint16_t> channel;
    for (const Topic& t : topics())
      channel[t.topic] =
          w.add_json_channel(t.topic, w.add_json_schema(t.schema_name, t.schema.dump()));
    for (const Message& m : session_messages(log, config.rig.basis.names(), channel))
      w.write(m.channel, m.time, m.json);
    w.flush_chunk();
    write_servo(w, channel.at("/ffrig/servo"), log, folder, config, auth);
    w.finish();
    for (const auto& [topic, id] : channel) {
      const auto n = w.message_counts().find(id);
      counts[topic] = n == w.message_counts().end() ? 0 : n->second;
    }
  } catch (...) {
    std::error_code ignored;
    fs::remove(partial, ignored);
    throw;
  }
  std::error_code ec;
  fs::rename(partial, out, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw McapError(fmt::format("{}: cannot be written ({})", out, ec.message()));
  }
  return counts;
}

}  // namespace ffrig::import
