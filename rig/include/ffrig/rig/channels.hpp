// The rig's channels, in one table: name, message type, who publishes it, who subscribes, how
// often, what it means. Everything else that lists channels comes from here: the constants the
// processes publish and subscribe with, the logger's subscription and its session log's choice,
// ffrig-status (`--channels` prints the table; the lcm-spy check and the README's table are
// checked against that output), and the port each channel travels on (channel_url, bus.hpp).
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <string>

namespace ffrig::rig {

/// Channel names. The per-sample ones are at most 15 characters so that LCM's std::string of
/// the channel name stays in the small-string buffer (no allocation per message in the loop).
namespace channel {
inline constexpr const char* kPlantInput = "FFRIG_PLANT_U";
inline constexpr const char* kPlantOutput = "FFRIG_PLANT_Y";
/// A multi-axis plant's y(k) of every axis in one message (stage_output_t), on axis 0's bus.
inline constexpr const char* kStageOutput = "FFRIG_STAGE_Y";
/// The servo samples in blocks (servo_block_t), the bus's way.
inline constexpr const char* kServoBlock = "FFRIG_SERVO_BLK";
/// One servo sample (servo_sample_t) an event: in task files ffrig-import and older controllers
/// wrote (every task file reader takes both), no longer on the bus.
inline constexpr const char* kServo = "FFRIG_SERVO";
inline constexpr const char* kTaskStart = "FFRIG_TASK_START";
inline constexpr const char* kTaskEnd = "FFRIG_TASK_END";
inline constexpr const char* kTheta = "FFRIG_THETA";
inline constexpr const char* kThetaDecision = "FFRIG_THETA_DECISION";
inline constexpr const char* kTunerRefusal = "FFRIG_TUNER_REFUSAL";
inline constexpr const char* kTaskFile = "FFRIG_TASK_FILE";
inline constexpr const char* kRepairRequest = "FFRIG_REPAIR_REQUEST";
inline constexpr const char* kSessionEnd = "FFRIG_SESSION_END";
inline constexpr const char* kHeartbeatPlant = "FFRIG_HEARTBEAT_PLANT";
inline constexpr const char* kHeartbeatController = "FFRIG_HEARTBEAT_CONTROLLER";
inline constexpr const char* kHeartbeatLogger = "FFRIG_HEARTBEAT_LOGGER";
inline constexpr const char* kHeartbeatTuner = "FFRIG_HEARTBEAT_TUNER";
/// FFRIG_HEARTBEAT_ + the process in capitals (heartbeat_channel()).
inline constexpr const char* kHeartbeatPrefix = "FFRIG_HEARTBEAT_";
/// The most ranges one repair_request_t carries (its decoder bounds n_ranges before allocating).
inline constexpr int kMaxRepairRanges = 128;
}  // namespace channel

/// How often a channel carries a message. kPerSample channels are the control loop's stream:
/// fixed-size types, kept out of the logger's session log.
/// (FFRIG_SERVO_BLK, a message per 64 samples, is the per-sample stream too.)
enum class ChannelRate : std::int8_t { kPerSample, kPerTask, kPerEvent, kPeriodic };

struct ChannelInfo {
  const char* name;
  const char* type;         ///< the ffrig_lcm type (lcmtypes/TYPE.lcm)
  const char* publisher;    ///< the process that publishes it
  const char* subscribers;  ///< the processes that subscribe to it, comma separated
  ChannelRate rate;
  const char* rate_text;  ///< the rate in words
  const char* meaning;
  /// On a udpm URL the channel travels on the URL's multicast group at its port + port_offset
  /// (bus.hpp, channel_url). 0: the control bus, the URL itself. The per-sample channels each
  /// have a port of their own, so that a process receives only the per-sample stream it
  /// subscribes to: the plant only u, the controller only y, the logger only the servo samples,
  /// the tuner and ffrig-status none (every socket on a port receives all of it).
  int port_offset = 0;
};

/// Every channel of the rig, in the order the README lists them.
inline constexpr std::array<ChannelInfo, 16> kChannels{{
    {channel::kPlantInput, "plant_input_t", "ffrig-controller", "ffrig-plant",
     ChannelRate::kPerSample, "1 per sample",
     "u(k) [N] with task id and sample index k; `resend` = 1 for a lockstep repeat", 1},
    {channel::kPlantOutput, "plant_output_t", "ffrig-plant", "ffrig-controller",
     ChannelRate::kPerSample, "1 per sample",
     "y(k) [m], the answer to u(k) (task, k, utime of the u answered)", 2},
    {channel::kStageOutput, "stage_output_t", "ffrig-plant (multi-axis)", "ffrig-controller --axis",
     ChannelRate::kPerSample, "1 per sample",
     "a multi-axis stage's y(k) of every axis in one message, on axis 0's bus (task, k, the "
     "step's utime, per axis y, the utime of the u answered and whether the entry is an answer)",
     2},
    {channel::kServoBlock, "servo_block_t", "ffrig-controller",
     "ffrig-logger, ffrig-tuner --live, ffrig-status --follow", ChannelRate::kPerSample,
     "1 per 64 samples",
     "up to 64 closed samples of a task, each task, k, r, u_ff, u_fb, u, y, e and `late` "
     "(realtime: y(k) missed its tick); full blocks during the task, the rest before its end, "
     "and the samples a repair request asks for",
     3},
    {channel::kTaskStart, "task_start_t", "ffrig-controller", "ffrig-logger, ffrig-tuner --live",
     ChannelRate::kPerTask, "1 per task",
     "task id, N, Ts, clock mode, method, theta in use, the basis (names, coefficients), the "
     "reference (settings, FNV-1a of r), last theta latency",
     0},
    {channel::kTaskEnd, "task_end_t", "ffrig-controller", "ffrig-logger, ffrig-tuner --live",
     ChannelRate::kPerTask, "1 per task",
     "theta, samples planned/sent/closed, status (complete, plant silent, shutdown), usable + "
     "reason, overruns, resends, stale y, loop heap calls, u→y latency p50/p99/max, rms(e), "
     "duration",
     0},
    {channel::kTheta, "theta_update_t", "ffrig-tuner", "ffrig-controller, ffrig-logger",
     ChannelRate::kPerEvent, "1 per update",
     "from task (and second task, m2), method, source, theta_prev, theta_next, delta, "
     "covariance, std, 95 % intervals, cond, residual rms, N, bootstrap steps, warnings",
     0},
    {channel::kThetaDecision, "theta_decision_t", "ffrig-controller", "ffrig-logger",
     ChannelRate::kPerEvent, "per theta message / missing theta",
     "accepted or why not (or which no-theta policy), theta for the next task", 0},
    {channel::kTunerRefusal, "tuner_refusal_t", "ffrig-tuner", "ffrig-controller, ffrig-logger",
     ChannelRate::kPerEvent, "per refused task",
     "task, source, reason (e.g. the missing sample ranges); no theta is sent for it", 0},
    {channel::kTaskFile, "task_file_t", "ffrig-logger", "ffrig-tuner --watch, ffrig-controller",
     ChannelRate::kPerTask, "1 per task",
     "the logger closed a task file: path, index, events, servo samples, missing, complete, "
     "FNV-1a checksum, failed (a write failed) and the problem",
     0},
    {channel::kRepairRequest, "repair_request_t", "ffrig-logger", "ffrig-controller",
     ChannelRate::kPerEvent, "after a task end with samples missing",
     "task, up to 128 missing ranges [first, last] of k, need_start (the task start was lost); "
     "the controller sends those servo samples again on FFRIG_SERVO_BLK",
     0},
    {channel::kSessionEnd, "session_end_t", "ffrig-controller", "ffrig-logger",
     ChannelRate::kPerEvent, "1 per session",
     "the controller's last word: complete (or why it stopped), tasks planned and run, updates "
     "applied and refused, converged after, final θ; the session report's outcome comes from it",
     0},
    {channel::kHeartbeatPlant, "heartbeat_t", "ffrig-plant", "ffrig-controller, ffrig-logger",
     ChannelRate::kPeriodic, "`[lcm] heartbeat_period`",
     "process, pid, seq, state (text) and state_code, task, received, decode errors, lost, "
     "last error",
     0},
    {channel::kHeartbeatController, "heartbeat_t", "ffrig-controller", "ffrig-logger",
     ChannelRate::kPeriodic, "`[lcm] heartbeat_period`",
     "as FFRIG_HEARTBEAT_PLANT; state_code SESSION_DONE / SESSION_STOPPED / FAILED when the "
     "session is over",
     0},
    {channel::kHeartbeatLogger, "heartbeat_t", "ffrig-logger", "ffrig-controller, ffrig-logger",
     ChannelRate::kPeriodic, "`[lcm] heartbeat_period`", "as FFRIG_HEARTBEAT_PLANT", 0},
    {channel::kHeartbeatTuner, "heartbeat_t", "ffrig-tuner", "ffrig-controller, ffrig-logger",
     ChannelRate::kPeriodic, "`[lcm] heartbeat_period`", "as FFRIG_HEARTBEAT_PLANT", 0},
}};

/// The row of `name`, nullptr if it is no channel of the rig.
const ChannelInfo* find_channel(const std::string& name);
/// True for the loop's per-sample stream (u, y, servo samples).
bool per_sample_channel(const std::string& name);
/// An LCM subscription regex matching exactly the table's channels.
std::string channels_regex();
/// "FFRIG_HEARTBEAT_PLANT" for "plant" etc.
std::string heartbeat_channel(const std::string& process);

/// The bus column of the table: "url" or "url port + N".
std::string channel_bus_text(const ChannelInfo& c);
/// The channel's port offset (0 for a name not in the table: the control bus).
int channel_port_offset(const std::string& name);

/// The table as a Markdown table (the README's "Channels" section is this, byte for byte).
std::string channels_markdown();
/// The table as JSON: an array of {channel, type, publisher, subscribers, rate, bus,
/// port_offset, meaning}.
nlohmann::json channels_json();

}  // namespace ffrig::rig
