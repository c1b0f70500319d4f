// A task's data from the rig's messages: a strict reader of LCM log files and the assembly of
// servo samples into TaskData, refusing anything incomplete. Used by ffrig-tuner (--log, --watch,
// --live) and ffrig-logger (the index's sample counts and gaps).
#pragma once

#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ffrig/errors.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/task_data.hpp"

namespace ffrig::rig {

/// A log file cannot be read (missing, not an LCM log, truncated); the message names the file
/// and the byte offset.
class LogFileError : public Error {
 public:
  using Error::Error;
};

/// A task's data cannot be used for an update; the message names the source, the task and what
/// is wrong (e.g. the missing sample ranges).
class TaskRefused : public Error {
 public:
  TaskRefused(std::int64_t task, const std::string& what) : Error(what), task_(task) {}
  std::int64_t task() const { return task_; }

 private:
  std::int64_t task_;
};

struct LogEvent {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;  ///< [us]
  std::string channel;
  std::vector<std::uint8_t> data;
  std::int64_t offset = 0;  ///< [bytes] where the event starts in the file
};

/// One event of an LCM log file in place: pointers into the file's bytes, nothing copied.
struct LogEventView {
  std::int64_t eventnum = 0;
  std::int64_t timestamp = 0;  ///< [us]
  const char* channel = nullptr;
  std::size_t channel_size = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::int64_t offset = 0;  ///< [bytes] where the event starts in the file
};

/// The LCM log format's event header: sync word, eventnum, timestamp, channel and data lengths.
inline constexpr std::size_t kLogEventHeaderBytes = 4 + 8 + 8 + 4 + 4;

/// The event at byte `offset` of a log file of `file_size` bytes whose header is at `p` (its
/// kLogEventHeaderBytes readable unless the file has fewer left); `count`: the events before
/// it. Fills `e` (channel and data point after the header at `p`) and returns the bytes the
/// whole event takes. @throws LogFileError as for_each_log_event: too few bytes left for a
/// header or for the event, no sync word, impossible lengths.
std::size_t log_event_at(const std::uint8_t* p, std::size_t offset, std::size_t file_size,
                         std::size_t count, const std::string& path, LogEventView& e);

/// The FNV-1a 64 `h` continued over the bytes of one event as an LCM log file holds it (header
/// big-endian: sync word, eventnum, timestamp, channel and data lengths; then the channel and
/// the data): the logger's running checksum of the task file it writes, equal to the file's
/// (file_fnv1a64) without reading it back.
std::uint64_t fnv1a64_log_event(std::uint64_t h, std::int64_t eventnum, std::int64_t timestamp,
                                const std::string& channel, const void* data, std::size_t size);

/// Calls `visit` for each event of the bytes of an LCM log file, in order, as strictly as
/// parse_log_bytes (the same errors, before any event past the damage is visited); copies
/// nothing. @throws LogFileError
void for_each_log_event(const std::vector<std::uint8_t>& bytes, const std::string& path,
                        const std::function<void(const LogEventView&)>& visit);

/// Every event of an LCM log file, strictly: the file must start with an event and end after
/// one. (lcm_eventlog skips garbage looking for the next sync word and reports a truncated last
/// event as the end of the file; a tuner must not estimate from such a file.)
/// @throws LogFileError
std::vector<LogEvent> read_log_file(const std::string& path);
/// The same from a file's bytes; `path` names it in errors. (The fuzz target's entry point.)
std::vector<LogEvent> parse_log_bytes(const std::vector<std::uint8_t>& bytes,
                                      const std::string& path);

/// The size limit of files read without the tuner's [tuner] max_file_bytes at hand (--log).
struct TunerFileDefaults {
  static constexpr std::int64_t kMaxBytes = std::int64_t{1} << 30;
};
/// A whole file, refused (LogFileError) if larger than `max_bytes`: the size is known before
/// anything is allocated.
std::vector<std::uint8_t> read_file_bytes(const std::string& path, std::int64_t max_bytes);

/// Index ranges [first, last] of the zero entries of `seen`.
std::vector<std::pair<long, long>> missing_ranges(const std::vector<std::uint8_t>& seen);
/// "k = 10..19, 30" (at most `limit` ranges, then "and N more").
std::string describe_ranges(const std::vector<std::pair<long, long>>& ranges,
                            std::size_t limit = 20);

/// What TaskAssembler::sample did with a servo sample.
enum class SampleFate {
  kNew,             ///< first copy of (task, k): used
  kExactDuplicate,  ///< every field equal to the copy already held: dropped silently
  kConflict,        ///< same (task, k) with other content: a fault, the task is refused
  kForeign,         ///< another task, or no task start yet: counted, not used
  kOutOfRange,      ///< k outside 0..N-1: counted, the task is refused
};

/// Collects one task: its start, servo samples (any order) and end.
class TaskAssembler {
 public:
  /// `max_samples`: a task start claiming more is a problem, and nothing is allocated for it.
  /// `keep_input_split`: also keep u_ff(k) and u_fb(k) (u_ff(), u_fb(); 16 more bytes a sample,
  /// which the tuner and logger do not hold: the estimators use neither).
  explicit TaskAssembler(std::string source, std::int64_t max_samples = MessageBounds{}.max_samples,
                         bool keep_input_split = false)
      : source_(std::move(source)),
        max_samples_(max_samples),
        keep_input_split_(keep_input_split) {}

  void start(const ffrig_lcm::task_start_t& m);
  /// A servo sample; samples of other tasks and indices out of range are counted, not used.
  /// An exact copy of a sample already held (a network duplicate, or a repair that raced the
  /// original) is dropped; a copy with other content is a conflict that refuses the task.
  SampleFate sample(const ffrig_lcm::servo_sample_t& s);
  void end(const ffrig_lcm::task_end_t& m);
  /// Forgets the task held, keeping the buffers' memory for the next one (`source` names it).
  void restart(std::string source);
  /// Allocates and touches the buffers for tasks of up to `n` samples.
  void reserve(std::size_t n);
  /// Something that makes the task unusable on its own (e.g. an event that does not decode).
  void problem(const std::string& what) { problems_.push_back(what); }

  const std::vector<std::string>& problems() const { return problems_; }
  bool started() const { return start_.has_value(); }
  bool ended() const { return end_.has_value(); }
  std::int64_t task() const { return start_ ? start_->task : task_hint_; }
  long samples_seen() const { return seen_count_; }
  /// Conflicting duplicates (same task and k, other content).
  long duplicates() const { return static_cast<long>(duplicates_.size()); }
  /// Exact copies dropped.
  long exact_duplicates() const { return exact_duplicates_; }
  std::vector<std::pair<long, long>> missing() const { return missing_ranges(seen_); }
  long expected_samples() const { return start_ ? static_cast<long>(start_->samples) : 0; }
  const std::optional<ffrig_lcm::task_start_t>& start_message() const { return start_; }
  const std::optional<ffrig_lcm::task_end_t>& end_message() const { return end_; }
  /// [N] Cff r and Cfb e per k (empty unless keep_input_split).
  const std::vector<double>& u_ff() const { return u_ff_; }
  const std::vector<double>& u_fb() const { return u_fb_; }

  /// The task's data. @throws TaskRefused "SOURCE: task J: ..." if the start or end is missing,
  /// samples are missing or duplicated, the controller marked it unusable, or it ran with
  /// another basis than `config`'s.
  TaskData take(const RigConfig& config) const;
  /// take() into `out` by swapping buffers (no copy, no allocation); the assembler then holds
  /// `out`'s old buffers until restart() and start(). @throws as take()
  void take_into(const RigConfig& config, TaskData& out);

 private:
  std::string source_;
  std::int64_t max_samples_;
  bool keep_input_split_;
  std::optional<ffrig_lcm::task_start_t> start_;
  std::optional<ffrig_lcm::task_end_t> end_;
  std::int64_t task_hint_ = -1;
  TaskData data_;
  std::vector<double> u_ff_, u_fb_;
  std::vector<std::uint8_t> seen_;
  std::vector<std::uint64_t> fingerprint_;  // per k: FNV-1a of every field of the sample held
  long seen_count_ = 0;
  long exact_duplicates_ = 0;
  std::vector<long> duplicates_;
  long out_of_range_ = 0;
  long foreign_ = 0;
  std::vector<std::string> problems_;

  void check(const RigConfig& config) const;  // take()'s refusals
};

/// A task file's events in file order into a TaskAssembler: each authenticated (with a key),
/// its length fields checked against the bounds before it is decoded; the task start, servo
/// samples and task end kept. task_from_log_bytes and TaskFileReader (task_file_reader.hpp)
/// both decode through it. Reusable: restart() keeps its buffers.
class TaskFileDecoder {
 public:
  TaskFileDecoder(const MessageBounds& bounds, const AuthSettings* auth,
                  bool keep_input_split = false);
  void restart(const std::string& path);
  void reserve(std::size_t n) { assembler_.reserve(n); }
  /// @throws LogFileError if the event is not authentic (the file is then not used at all).
  void event(const LogEventView& e);
  /// After the last event. @throws LogFileError (the file holds no task), TaskRefused.
  void take(const RigConfig& config, TaskData& out);
  const TaskAssembler& assembler() const { return assembler_; }

 private:
  void check_holds_a_task() const;
  /// event() after its authentication: `size` is the payload's.
  void decode_event(const LogEventView& e, std::size_t size);
  [[noreturn]] void refuse_unauthentic(const LogEventView& e) const;

  MessageBounds bounds_;
  const AuthSettings* auth_;
  std::string path_;
  TaskAssembler assembler_;
  std::optional<LogVerifier> verifier_;
  std::size_t events_ = 0;
  ffrig_lcm::servo_sample_t servo_{};
  ffrig_lcm::servo_block_t block_{};
  std::string name_, why_;  // the rig's channel names fit the small-string buffer

 public:
  /// For task_from_log_bytes' input split.
  const std::vector<double>& u_ff() const { return assembler_.u_ff(); }
  const std::vector<double>& u_fb() const { return assembler_.u_fb(); }
};

/// One task from its log file (as the logger writes it); every event's length fields are
/// checked against `bounds` before it is decoded. With a key in `auth`, every event must be
/// authentic (auth.hpp: LogVerifier), of session `auth->session` (0: of any one session),
/// otherwise the file is refused naming the event. @throws LogFileError, TaskRefused.
TaskData read_task_file(const std::string& path, const RigConfig& config,
                        const MessageBounds& bounds = {}, const AuthSettings* auth = nullptr);
/// A task's data and the two parts of its u (servo_sample_t's u_ff and u_fb).
struct TaskWithInputSplit {
  TaskData data;
  std::vector<double> u_ff;  ///< [N] Cff(theta) r
  std::vector<double> u_fb;  ///< [N] Cfb e
};
/// read_task_file that also keeps u_ff(k) and u_fb(k): ffrig-report's servo.csv.
TaskWithInputSplit read_task_file_with_input_split(const std::string& path, const RigConfig& config,
                                                   const MessageBounds& bounds = {},
                                                   const AuthSettings* auth = nullptr);
/// The same from the file's bytes (read_confined_file's, or a fuzzer's).
TaskData task_from_log_bytes(const std::vector<std::uint8_t>& bytes, const std::string& path,
                             const RigConfig& config, const MessageBounds& bounds,
                             const AuthSettings* auth = nullptr);

}  // namespace ffrig::rig
