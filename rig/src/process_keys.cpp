#include "ffrig/rig/process_keys.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "ffrig/rig/auth.hpp"

namespace ffrig::rig {
namespace {

using Json = nlohmann::json;
constexpr double kLong = 86400.0;  // [s] a day: the bound of the waits that may be long
// Bounds of received length fields: below 2^31 / 8 so that no count times 8 bytes overflows.
constexpr std::int64_t kMaxCount = std::int64_t{1} << 27;

// A key read by TomlSection's reader of its type, within [lo, hi], and its value.
#define FFRIG_NUMBER(section, key, lo, hi)                                           \
  [](TomlSection& s, ProcessSettings& p) { s.number(#key, p.section.key, lo, hi); }, \
      [](const ProcessSettings& p) -> Json { return p.section.key; }
#define FFRIG_INTEGER(section, key, lo, hi)                                           \
  [](TomlSection& s, ProcessSettings& p) { s.integer(#key, p.section.key, lo, hi); }, \
      [](const ProcessSettings& p) -> Json { return p.section.key; }
#define FFRIG_BOOLEAN(section, key)                                           \
  [](TomlSection& s, ProcessSettings& p) { s.boolean(#key, p.section.key); }, \
      [](const ProcessSettings& p) -> Json { return p.section.key; }
#define FFRIG_STRING(section, key)                                           \
  [](TomlSection& s, ProcessSettings& p) { s.string(#key, p.section.key); }, \
      [](const ProcessSettings& p) -> Json { return p.section.key; }
#define FFRIG_BOUND(key, lo, hi)                                                         \
  [](TomlSection& s, ProcessSettings& p) { s.integer(#key, p.lcm.bounds.key, lo, hi); }, \
      [](const ProcessSettings& p) -> Json { return p.lcm.bounds.key; }

// The realtime clock's keys of the two loop processes (the controller and the plant), alike.
// clang-format off
#define FFRIG_LOOP_REALTIME_KEYS(section)                                                 \
  {"realtime_priority", "integer in 0 .. 99", "",                                         \
   "realtime clock: SCHED_FIFO priority (0: leave as is)",                                \
   FFRIG_INTEGER(section, realtime_priority, 0, 99)},                                     \
  {"lock_memory", "boolean", "", "realtime clock: mlockall before the bus opens",         \
   FFRIG_BOOLEAN(section, lock_memory)},                                                  \
  {"cpu", "integer", "", "realtime clock: pin to this CPU (-1: no pinning)",              \
   FFRIG_INTEGER(section, cpu, -1, 4095)}
// clang-format on

// [plant_sim]'s fault injection: sample indices k >= 0 (the same k in every task of
// fault_tasks), or task ids >= 0 (`what`).
void read_sample_indices(TomlSection& plant, const char* key, std::vector<std::int64_t>& out,
                         const char* what = "a sample index k") {
  std::vector<double> ks;
  if (!plant.numbers(key, ks)) return;
  for (double k : ks) {
    if (!(k >= 0 && k < 1e12 && k == std::floor(k)))
      plant.fail(*plant.get(key), fmt::format("{}: {} is not {} >= 0", key, k, what));
    out.push_back(static_cast<std::int64_t>(k));
  }
}
#define FFRIG_SAMPLES(key)                                                                   \
  [](TomlSection& s, ProcessSettings& p) { read_sample_indices(s, #key, p.plant_sim.key); }, \
      [](const ProcessSettings& p) -> Json { return p.plant_sim.key; }

std::vector<ProcessSectionInfo> build_sections() {
  return {
      {"lcm",
       "the bus every process joins, its key and the bounds of what it accepts",
       {
           {"url", "string: a provider URL", "",
            "the LCM provider (udpm://239.255.76.67:7667?ttl=0: this host only; ttl=1 reaches "
            "other hosts)",
            [](TomlSection& s, ProcessSettings& p) {
              if (const toml::node* n = s.string("url", p.lcm.url))
                if (p.lcm.url.find("://") == std::string::npos)
                  s.fail(*n,
                         "url: expected a provider URL such as udpm://239.255.76.67:7667?ttl=0");
            },
            [](const ProcessSettings& p) -> Json { return p.lcm.url; }},
           {"recv_buf_size", "integer", "bytes",
            "SO_RCVBUF asked for on udpm URLs that do not set it (capped by net.core.rmem_max)",
            FFRIG_INTEGER(lcm, recv_buf_size, 0, std::int64_t{1} << 30)},
           {"queue_capacity", "integer", "messages",
            "queue of each subscription between two handle() calls",
            FFRIG_INTEGER(lcm, queue_capacity, 1, 100000000)},
           {"heartbeat_period", "number", "s", "every process's heartbeat period",
            FFRIG_NUMBER(lcm, heartbeat_period, 0.01, 60.0)},
           {"key_file", "string: a path", "",
            "the bus key, a file only its owner can read (\"\": none; --key-file, --insecure)",
            FFRIG_STRING(lcm, key_file)},
           {"session_id", "string: hex", "",
            "shared by every process of one session; a message of another session is refused "
            "(\"\": session 0)",
            [](TomlSection& s, ProcessSettings& p) {
              if (const toml::node* n = s.string("session_id", p.lcm.session_id)) {
                try {
                  parse_session_id(p.lcm.session_id);
                } catch (const AuthError& e) {
                  s.fail(*n, std::string("session_id: ") + e.what());
                }
              }
            },
            [](const ProcessSettings& p) -> Json { return p.lcm.session_id; }},
           {"max_n_theta", "integer", "", "largest n_theta a received message may claim",
            FFRIG_BOUND(max_n_theta, 1, 4096)},
           {"max_basis_length", "integer", "",
            "largest basis function (FIR taps) a received message may claim",
            FFRIG_BOUND(max_basis_length, 1, 1 << 20)},
           {"max_samples", "integer", "", "largest N of a task a received message may claim",
            FFRIG_BOUND(max_samples, 10, kMaxCount)},
           {"max_string_bytes", "integer", "bytes", "largest string in a received message",
            FFRIG_BOUND(max_string_bytes, 256, 1 << 24)},
           {"max_warnings", "integer", "", "most warnings a received update may carry",
            FFRIG_BOUND(max_warnings, 0, 1 << 16)},
       }},
      {"controller",
       "ffrig-controller: the task loop, its clock, and what it waits for",
       {
           {"clock", "string: lockstep | realtime", "",
            "lockstep: wait for each y(k); realtime: a tick every Ts",
            [](TomlSection& s, ProcessSettings& p) {
              std::string clock = clock_mode_name(p.controller.clock);
              s.string("clock", clock, {"lockstep", "realtime"});
              p.controller.clock =
                  clock == "realtime" ? ClockMode::kRealtime : ClockMode::kLockstep;
            },
            [](const ProcessSettings& p) -> Json { return clock_mode_name(p.controller.clock); }},
           {"no_theta", "string: wait | repeat | stop", "",
            "no theta within theta_timeout after a task: keep waiting, run the next task with the "
            "same theta, or end the session",
            [](TomlSection& s, ProcessSettings& p) {
              std::string policy = no_theta_policy_name(p.controller.no_theta);
              s.string("no_theta", policy, {"wait", "repeat", "stop"});
              p.controller.no_theta = policy == "wait"   ? NoThetaPolicy::kWait
                                      : policy == "stop" ? NoThetaPolicy::kStop
                                                         : NoThetaPolicy::kRepeat;
            },
            [](const ProcessSettings& p) -> Json {
              return no_theta_policy_name(p.controller.no_theta);
            }},
           {"theta_timeout", "number", "s", "wait for theta after a task before no_theta applies",
            FFRIG_NUMBER(controller, theta_timeout, 0.001, kLong)},
           {"plant_timeout", "number", "s", "no y(k) this long: the task is stopped",
            FFRIG_NUMBER(controller, plant_timeout, 0.001, 60.0)},
           {"resend_after", "number", "s", "re-send u(k) if y(k) is this late (both clocks)",
            FFRIG_NUMBER(controller, resend_after, 0.0001, 60.0)},
           {"max_overruns", nullptr, "", "",
            [](TomlSection& s, ProcessSettings&) {
              if (const toml::node* n = s.get("max_overruns"))
                s.fail(*n,
                       "max_overruns: removed: in the realtime clock the controller waits for a "
                       "late y(k) and its data stay exact, so late ticks no longer make a task "
                       "unusable (README, \"The realtime clock\"); delete the key");
            },
            [](const ProcessSettings&) -> Json { return nullptr; }},
           {"wait_for", "array of strings: plant | logger | tuner", "",
            "processes whose heartbeat must be seen before the first task",
            [](TomlSection& s, ProcessSettings& p) {
              s.strings("wait_for", p.controller.wait_for, {"plant", "logger", "tuner"});
            },
            [](const ProcessSettings& p) -> Json { return p.controller.wait_for; }},
           {"startup_timeout", "number", "s", "wait this long for wait_for",
            FFRIG_NUMBER(controller, startup_timeout, 0.0, kLong)},
           FFRIG_LOOP_REALTIME_KEYS(controller),
           {"summary", "string: a path", "",
            "write the session summary here (controller.json; \"\": none)",
            FFRIG_STRING(controller, summary)},
           {"task_file_timeout", "number", "s",
            "after a task: wait this long for the logger's task file, answering its repair "
            "requests",
            FFRIG_NUMBER(controller, task_file_timeout, 0.0, kLong)},
           {"end_resend_after", "number", "s", "no task file yet: publish the task end again",
            FFRIG_NUMBER(controller, end_resend_after, 0.001, 60.0)},
           {"theta_reask_after", "number", "s", "no theta yet: publish the task end again",
            FFRIG_NUMBER(controller, theta_reask_after, 0.001, kLong)},
           {"frozen", "boolean", "",
            "a frozen evaluation: every task runs with [tuning] theta_init, no theta is applied",
            FFRIG_BOOLEAN(controller, frozen)},
       }},
      {"logger",
       "ffrig-logger: the session folder and the repair of missing samples",
       {
           {"dir", "string: a path", "",
            "the session folder (strftime patterns expanded at start-up)",
            [](TomlSection& s, ProcessSettings& p) {
              if (const toml::node* n = s.string("dir", p.logger.dir))
                if (p.logger.dir.empty()) s.fail(*n, "dir: must not be empty");
            },
            [](const ProcessSettings& p) -> Json { return p.logger.dir; }},
           {"nice", "integer in 0 .. 19", "",
            "nice value at start: never above the control loop (0: unchanged)",
            FFRIG_INTEGER(logger, nice, 0, 19)},
           {"realtime_priority", "integer in 0 .. 98", "",
            "realtime clock: SCHED_FIFO priority, below the loop's (0: nice only)",
            FFRIG_INTEGER(logger, realtime_priority, 0, 98)},
           {"repair_timeout", "number", "s",
            "after a task end with samples missing: keep the file open this long for repairs",
            FFRIG_NUMBER(logger, repair_timeout, 0.0, kLong)},
           {"repair_interval", "number", "s", "ask the controller for missing samples this often",
            FFRIG_NUMBER(logger, repair_interval, 0.001, 60.0)},
       }},
      {"tuner",
       "ffrig-tuner --live / --watch",
       {
           {"verify_checksum", "boolean", "", "--watch: check each task file's announced checksum",
            FFRIG_BOOLEAN(tuner, verify_checksum)},
           {"live_idle_timeout", "number", "s",
            "--live: a started task silent this long is refused",
            FFRIG_NUMBER(tuner, live_idle_timeout, 0.01, kLong)},
           {"nice", "integer in 0 .. 19", "", "nice value: never above the loop (0: unchanged)",
            FFRIG_INTEGER(tuner, nice, 0, 19)},
           {"realtime_priority", "integer in 0 .. 98", "",
            "realtime clock: SCHED_FIFO priority, below the loop's (0: nice only)",
            FFRIG_INTEGER(tuner, realtime_priority, 0, 98)},
           {"max_file_bytes", "integer", "bytes", "--watch: a larger task file is refused unread",
            FFRIG_INTEGER(tuner, max_file_bytes, 1024, std::int64_t{1} << 40)},
           {"read_timeout", "number", "s", "--watch: reading one task file takes at most this long",
            FFRIG_NUMBER(tuner, read_timeout, 0.01, kLong)},
       }},
      {"plant_sim",
       "ffrig-plant-sim: the simulated plant's noise, priority and injected faults",
       {
           {"realization", "integer", "", "noise realization (with [rig] seed and the task id)",
            FFRIG_INTEGER(plant_sim, realization, 0, std::numeric_limits<std::int64_t>::max())},
           FFRIG_LOOP_REALTIME_KEYS(plant_sim),
           {"stall_at", "array of integers", "",
            "tests: delay the first answer to u(k) by stall_ms at these k",
            FFRIG_SAMPLES(stall_at)},
           {"lose_u_at", "array of integers", "", "tests: lose the first send of u(k) at these k",
            FFRIG_SAMPLES(lose_u_at)},
           {"lose_y_at", "array of integers", "", "tests: lose the first y(k) at these k",
            FFRIG_SAMPLES(lose_y_at)},
           {"stall_ms", "number", "ms", "the stall of stall_at",
            FFRIG_NUMBER(plant_sim, stall_ms, 0.0, 10000.0)},
           {"fault_tasks", "array of integers", "",
            "tests: the task ids stall_at, lose_u_at and lose_y_at act in (empty: every task)",
            [](TomlSection& s, ProcessSettings& p) {
              read_sample_indices(s, "fault_tasks", p.plant_sim.fault_tasks, "a task id");
            },
            [](const ProcessSettings& p) -> Json { return p.plant_sim.fault_tasks; }},
           {"fault_axes", "array of strings", "",
            "tests, a multi-axis stage: the axes whose u and y the fault points act on (empty: "
            "every axis)",
            [](TomlSection& s, ProcessSettings& p) {
              s.strings("fault_axes", p.plant_sim.fault_axes);
            },
            [](const ProcessSettings& p) -> Json { return p.plant_sim.fault_axes; }},
       }},
  };
}

#undef FFRIG_NUMBER
#undef FFRIG_INTEGER
#undef FFRIG_BOOLEAN
#undef FFRIG_STRING
#undef FFRIG_BOUND
#undef FFRIG_SAMPLES
#undef FFRIG_LOOP_REALTIME_KEYS

}  // namespace

const std::vector<ProcessSectionInfo>& process_sections() {
  static const std::vector<ProcessSectionInfo> sections = build_sections();
  return sections;
}

nlohmann::json process_values(const ProcessSettings& settings) {
  return config_values(process_sections(), settings);
}

std::string process_reference() { return config_reference(process_sections(), ProcessSettings{}); }

}  // namespace ffrig::rig
