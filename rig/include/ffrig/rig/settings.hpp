// The process sections of the rig's one TOML file ([lcm], [controller], [logger], [tuner],
// [plant_sim]); the core loader (ffrig_config) reads the rest and leaves these to the processes.
// Plain values with the defaults documented in config/paper.toml.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig::rig {

enum class ClockMode {
  kLockstep,  ///< publish u(k), wait for y(k): as fast as the bus allows
  kRealtime,  ///< a tick every Ts on CLOCK_MONOTONIC (absolute sleeps); a late y(k) is waited
              ///< for and counted (README, "The realtime clock")
};
enum class NoThetaPolicy {
  kWait,    ///< keep waiting for a theta (saying so every theta_timeout)
  kRepeat,  ///< run the next task with the same theta
  kStop,    ///< end the session
};
const char* clock_mode_name(ClockMode mode);
const char* no_theta_policy_name(NoThetaPolicy policy);

struct LcmSettings {
  /// Provider URL; the default is host-only (ttl=0). ttl=1 reaches other hosts.
  std::string url = "udpm://239.255.76.67:7667?ttl=0";
  /// [bytes] SO_RCVBUF asked for on udpm URLs that do not set recv_buf_size themselves
  /// (the kernel caps it at net.core.rmem_max).
  std::int64_t recv_buf_size = 4 << 20;
  /// [messages] queue of each subscription between two handle() calls (LCM's default: 30).
  std::int64_t queue_capacity = 100000;
  double heartbeat_period = 0.5;  ///< [s]
  /// The bus key (auth.hpp): a file only its owner can read; "" none (--key-file, or
  /// --insecure on a trusted bus).
  std::string key_file;
  /// Hex id shared by every process of one session (scripts/rig draws one per session); a
  /// message from another session is refused. "" is session 0.
  std::string session_id;
  /// Largest lengths a received message may claim (max_n_theta, max_samples, ...).
  MessageBounds bounds;
};

struct ControllerSettings {
  ClockMode clock = ClockMode::kLockstep;
  NoThetaPolicy no_theta = NoThetaPolicy::kRepeat;
  double theta_timeout = 10.0;  ///< [s] wait for theta after a task before the policy applies
  double plant_timeout = 0.5;   ///< [s] no y(k) this long: the task is stopped
  double resend_after = 0.02;   ///< [s] re-send u(k) if y(k) is this late (both clocks)
  /// Processes whose heartbeat must be seen before the first task (plant, logger, tuner).
  std::vector<std::string> wait_for = {"plant", "logger", "tuner"};
  double startup_timeout = 10.0;  ///< [s] for wait_for
  int realtime_priority = 80;     ///< realtime clock: SCHED_FIFO priority (0: leave as is)
  bool lock_memory = true;        ///< realtime clock: mlockall before the bus opens
  int cpu = -1;                   ///< realtime clock: pin to this CPU (-1: no pinning)
  std::string summary;            ///< write a JSON summary of the session here ("" none)
  /// [s] after a task: wait this long for the logger's task file, answering its repair requests
  /// (only if a logger heartbeat was seen); then go on without it, saying so.
  double task_file_timeout = 5.0;
  double end_resend_after = 0.3;   ///< [s] no task file yet: publish the task end again
  double theta_reask_after = 2.0;  ///< [s] no theta yet: publish the task end again (re-announce)
  /// A frozen evaluation: every task runs with [tuning] theta_init; no theta is waited for,
  /// asked for or applied (a theta that comes is refused), and the session end says "frozen".
  bool frozen = false;
};

struct LoggerSettings {
  /// Session folder; strftime patterns are expanded at start-up.
  std::string dir = "sessions/%Y%m%d-%H%M%S";
  int nice = 0;  ///< nice value at start, >= 0: never above the control loop (0: unchanged)
  /// Realtime clock: SCHED_FIFO priority, below the loop's (plant and controller), so that
  /// background load cannot starve the recording while the loop still comes first (0: nice only).
  int realtime_priority = 70;
  /// [s] after a task end with samples missing: keep the file open this long for late samples
  /// and repairs (asking the controller again every repair_interval), then close it incomplete.
  double repair_timeout = 3.0;
  double repair_interval = 0.1;  ///< [s]
};

struct TunerSettings {
  bool verify_checksum = true;     ///< --watch: check the announced checksum of each task file
  double live_idle_timeout = 2.0;  ///< [s] --live: a started task silent this long is refused
  int nice = 0;  ///< nice value of --live / --watch, >= 0: never above the loop (0: unchanged)
  /// Realtime clock, --live / --watch: SCHED_FIFO priority below the loop's (0: nice only). Its
  /// socket receives the whole multicast group; starved, it would drop the task file message.
  int realtime_priority = 60;
  /// [bytes] --watch: a task file larger than this is refused unread.
  std::int64_t max_file_bytes = std::int64_t{256} << 20;
  /// [s] --watch: reading one task file takes at most this long, else it is refused.
  double read_timeout = 5.0;
};

struct PlantSimSettings {
  std::int64_t realization = 0;  ///< noise realization (with seed and task id)
  int realtime_priority = 80;    ///< realtime clock: SCHED_FIFO priority (0: leave as is)
  bool lock_memory = true;       ///< realtime clock: mlockall before the bus opens
  int cpu = -1;                  ///< realtime clock: pin to this CPU (-1: no pinning)
  /// Fault injection for tests, the same k in every task: the first answer to u(k) is delayed
  /// by stall_ms (the plant's thread sleeps: every message behind it waits too); the first send
  /// of u(k) is lost (lose_u_at: not stepped, not answered); the first y(k) is lost (lose_y_at).
  std::vector<std::int64_t> stall_at, lose_u_at, lose_y_at;
  double stall_ms = 0.0;  ///< [ms]
  /// The task ids the fault points act in (empty: every task).
  std::vector<std::int64_t> fault_tasks;
  /// A multi-axis stage: the axes (by name) whose u and y the fault points act on (empty: every
  /// axis); a one-axis plant refuses a non-empty list.
  std::vector<std::string> fault_axes;
};

struct ProcessSettings {
  LcmSettings lcm;
  ControllerSettings controller;
  LoggerSettings logger;
  TunerSettings tuner;
  PlantSimSettings plant_sim;
};

/// The whole file: the rig (core loader) and the process sections (strict: unknown keys are
/// errors). @throws ConfigError "FILE:LINE:COL: [section] key: ...".
struct LoadedConfig {
  std::string path;
  RigConfig rig;
  ProcessSettings process;
};
/// `overrides`: --set section.key=value, applied before validation (config_overrides.hpp).
LoadedConfig load_config(const std::string& path, const std::vector<std::string>& overrides = {});
ProcessSettings parse_process_settings(const std::string& text, const std::string& source);

}  // namespace ffrig::rig
