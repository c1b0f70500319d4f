// ffrig-logger: records the rig's channels into standard LCM log files (lcm::LogFile, readable
// by lcm-logplayer): one file per task (everything on the bus from its task start to its task
// end, then the servo samples a repair brings, then the task end once, last) and session.lcmlog
// (the control traffic of the whole session: task starts and ends, theta, decisions, refusals,
// announcements, heartbeats). After each task it rewrites index.json (theta, sample counts, missing
// ranges, checksum) and announces the file on FFRIG_TASK_FILE.
//
// Faults (README.md, "Faults"): after a task end with samples missing, the file stays open for
// late samples and the logger asks the controller for the rest on FFRIG_REPAIR_REQUEST until
// the file is whole or [logger] repair_timeout passes. Exact duplicates are dropped, conflicting
// ones kept (the task is refused). A task file is written as task_NNNN.lcmlog.part, renamed,
// read back with the tuner's own reader (task_file_reader.hpp: a file the tuner would refuse is
// never indexed or announced as complete), announced (the tuner reads it from the page cache), then
// fsynced with its folder; the index is replaced atomically after that; a finished task file is
// never reopened. A restarted logger loads the session's index.json and appends. A failed write
// (ENOSPC, EIO) marks the task failed, on the bus and in the index; the logger goes on.
#include "logger_node.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "ffrig/records/index.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/realtime.hpp"
#include "ffrig/rig/repair.hpp"
#include "ffrig/rig/task_file_reader.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

std::int64_t seconds_ns(double s) { return static_cast<std::int64_t>(s * 1e9); }

/// fsync of a file or folder by path; "" or the error.
std::string fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return std::strerror(errno);
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  return rc == 0 ? "" : std::strerror(err);
}

/// Writes `text` to `path` through a temporary file, fsynced and renamed (the old file stays
/// whole if anything fails). "" or what failed.
std::string replace_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return fmt::format("cannot create {}: {}", tmp, std::strerror(errno));
  std::size_t done = 0;
  std::string error;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = fmt::format("cannot write {}: {}", tmp, std::strerror(errno));
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (error.empty() && ::fsync(fd) != 0)
    error = fmt::format("cannot fsync {}: {}", tmp, std::strerror(errno));
  if (::close(fd) != 0 && error.empty())
    error = fmt::format("cannot close {}: {}", tmp, std::strerror(errno));
  if (error.empty() && ::rename(tmp.c_str(), path.c_str()) != 0)
    error = fmt::format("cannot rename {} to {}: {}", tmp, path, std::strerror(errno));
  if (!error.empty()) {
    ::unlink(tmp.c_str());
    return error;
  }
  fsync_path(fs::path(path).parent_path().string(), true);
  return "";
}

class LoggerNodeImpl {
 public:
  /// `servo`: where the servo samples come from (`lcm` itself, or their own port).
  LoggerNodeImpl(const LoadedConfig& config, const std::string& dir, lcm::LCM& lcm, lcm::LCM& servo,
                 Heartbeat& heartbeat, const AuthSettings& auth)
      : config_(config),
        dir_(fs::absolute(dir)),
        lcm_(lcm),
        heartbeat_(heartbeat),
        signer_(auth),
        verifier_(auth, "ffrig-logger", &heartbeat, config.process.lcm.bounds),
        auth_(auth),
        tuner_reader_(config.rig, config.process.lcm.bounds, &auth_) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec)
      throw IoError(
          fmt::format("cannot create the log folder {}: {}", dir_.string(), ec.message()));
    index_path_ = (dir_ / "index.json").string();
    session_path_ = (dir_ / "session.lcmlog").string();
    const bool resume = fs::exists(index_path_);
    if (resume)
      load_index();
    else
      index_ = {dir_.string(), config.path, {}};
    // A restarted logger appends to the session log instead of truncating it.
    session_ = std::make_unique<lcm::LogFile>(session_path_, resume ? "a" : "w");
    if (!session_->good()) throw IoError(fmt::format("cannot write {}", session_path_));
    if (resume) find_orphans();
    if (const std::string e = write_index(); !e.empty()) throw IoError(e);
    // Every channel of the rig's table (rig/channels.hpp), and nothing else. On udpm the
    // per-sample ones travel on ports of their own: of those only the servo blocks are taken.
    const int capacity = static_cast<int>(config.process.lcm.queue_capacity);
    lcm_.subscribe(channels_regex(), &LoggerNodeImpl::on_message, this)->setQueueCapacity(capacity);
    if (&servo != &lcm_)
      servo.subscribe(channel::kServoBlock, &LoggerNodeImpl::on_message, this)
          ->setQueueCapacity(capacity);
  }

  const fs::path& dir() const { return dir_; }
  std::size_t tasks_in_index() const { return index_.tasks.size(); }

  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
    // Only authentic messages are logged, with their trailer: a task file replays authenticated
    // and the tuner verifies it.
    const long payload = verifier_.accept(rb, channel);  // the LCM encoding's size
    if (payload < 0) return;
    try {
      record(rb, channel, static_cast<std::size_t>(payload));
    } catch (const std::exception& e) {
      note_error(fmt::format("error recording a message on {}: {}", channel, e.what()));
    }
  }

  /// Timers: repeat a repair request, close a task whose repair deadline passed.
  void tick() noexcept {
    try {
      if (!task_file_ || !end_seen_) return;
      const std::int64_t now = monotonic_ns();
      if (now >= repair_deadline_ns_) {
        finish_task(fmt::format("samples still missing {} s after the task end (repair_timeout)",
                                config_.process.logger.repair_timeout));
      } else if (now >= next_request_ns_) {
        request_repair(assembler_->task(), false);
      }
    } catch (const std::exception& e) {
      note_error(fmt::format("error closing a task: {}", e.what()));
    }
  }

  /// Closes an open task file as incomplete (shutdown) and the session log.
  void close(const std::string& why) {
    if (task_file_) finish_task(end_seen_ ? "samples missing at shutdown" : why);
    adopt_orphans();
    session_.reset();
  }

 private:
  void note_error(const std::string& what) {
    heartbeat_.set_last_error(what);
    fmt::print(stderr, "ffrig-logger: {}\n", what);
  }

  /// Appends one event; false (and the error remembered) if the write failed.
  bool write(lcm::LogFile& file, const lcm::ReceiveBuffer* rb, const std::string& channel,
             std::int64_t& eventnum) {
    lcm::LogEvent ev;
    ev.eventnum = eventnum++;
    ev.timestamp = rb->recv_utime;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(rb->data_size);
    ev.data = rb->data;
    if (file.writeEvent(&ev) == 0 && !std::ferror(file.getFilePtr())) return true;
    return false;
  }

  /// An event into the open task file. After the task's end arrived (kept, written last) only
  /// its servo samples go in; the rest is in the session log. So whatever the end's sender
  /// sends after it (the end again while a repair runs: end_resend_after) stays behind the end
  /// and each sender's sequence numbers grow through the file, as the tuner's reader demands.
  void write_task_event(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    if (end_seen_ && channel != channel::kServoBlock) return;
    append_task_event(rb, channel);
  }

  void append_task_event(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    if (!task_file_ || !task_write_error_.empty()) return;
    const std::int64_t eventnum = task_events_;
    if (!write(*task_file_, rb, channel, task_events_)) {
      task_write_error_ = fmt::format("write failed: {}", std::strerror(errno));
      return;
    }
    // The announcement's checksum, kept as the file grows: at the task end it is at hand
    // instead of a read of the whole file (1.1 MB at N = 6000) between task end and theta.
    // (liblcm numbers the events of a file 0, 1, ... as they are written, as task_events_.)
    task_fnv_ =
        fnv1a64_log_event(task_fnv_, eventnum, rb->recv_utime, channel, rb->data, rb->data_size);
  }

  void write_session_event(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    if (!session_) return;
    if (!write(*session_, rb, channel, session_events_) && !session_write_failed_) {
      session_write_failed_ = true;  // said once; the task files and the index matter more
      note_error(fmt::format("cannot write {}: {}", session_path_, std::strerror(errno)));
    }
  }

  bool decode_failed(const std::string& why) {
    heartbeat_.count_decode_error();
    fmt::print(stderr, "ffrig-logger: {} (logged as is)\n", why);
    return true;
  }

  /// `size`: the message's LCM encoding (rb holds the authentication trailer after it).
  void record(const lcm::ReceiveBuffer* rb, const std::string& channel, std::size_t size) {
    heartbeat_.count_received();
    const MessageBounds& bounds = config_.process.lcm.bounds;
    std::string why;
    // The session log holds the control traffic: everything but the per-sample stream.
    if (!per_sample_channel(channel)) write_session_event(rb, channel);
    if (channel == channel::kServoBlock) return on_servo_block(rb, channel, size);
    if (channel == channel::kTaskStart) {
      ffrig_lcm::task_start_t m{};
      if (!decode_bounded(m, rb->data, size, bounds, channel::kTaskStart, why)) {
        decode_failed(why);
        write_task_event(rb, channel);
        return;
      }
      return on_task_start(m, rb, channel);
    }
    if (channel == channel::kTaskEnd) {
      ffrig_lcm::task_end_t m{};
      if (!decode_bounded(m, rb->data, size, bounds, channel::kTaskEnd, why)) {
        decode_failed(why);
        write_task_event(rb, channel);
        return;
      }
      // The open task's end goes into its file when the file is whole, after every sample: a
      // task's last block can reach the servo socket after the end reached the control socket,
      // and a file replayed in order (lcm-logplayer into ffrig-tuner --live) must end with it.
      // It is written once: the controller's repeats while the repair runs (end_resend_after)
      // carry newer sequence numbers of the same sender; one of them before the kept end would
      // make the file's sequence go backwards, which the tuner refuses as a replay.
      if (task_file_ && assembler_->task() == m.task) {
        if (!end_seen_) keep_end(rb);
      } else {
        write_task_event(rb, channel);
      }
      on_task_end(m);
      return;
    }
    write_task_event(rb, channel);
  }

  void keep_end(const lcm::ReceiveBuffer* rb) {
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    end_bytes_.assign(p, p + rb->data_size);
    end_recv_utime_ = rb->recv_utime;
    end_kept_ = true;
  }

  /// The kept task end into the task file (finish_task, before the file closes).
  void write_kept_end() {
    if (!end_kept_) return;
    end_kept_ = false;
    lcm::ReceiveBuffer b{};
    b.data = end_bytes_.data();
    b.data_size = static_cast<std::uint32_t>(end_bytes_.size());
    b.recv_utime = end_recv_utime_;
    append_task_event(&b, channel::kTaskEnd);
  }

  void on_task_start(const ffrig_lcm::task_start_t& m, const lcm::ReceiveBuffer* rb,
                     const std::string& channel) {
    if (announced_.count(m.task)) {
      // A replayed or repeated start of a finished task never reopens its file.
      fmt::print(stderr, "ffrig-logger: task start of task {}, whose file is finished: ignored\n",
                 m.task);
      return;
    }
    if (task_file_ && assembler_->task() == m.task) return;  // sent again (repair): open already
    if (task_file_)
      finish_task(
          fmt::format("task {} started before task {} was whole", m.task, assembler_->task()));
    // A task cut off by a restart of this logger is logged again from the start if the
    // controller sends it again (it keeps the samples); the others are entered as incomplete.
    orphans_.erase(m.task);
    adopt_orphans();
    open_task(m);
    write_task_event(rb, channel);
    // The blocks of this task that came before its start, after it in the file.
    std::vector<EarlyBlock> early;
    early.swap(early_);
    for (EarlyBlock& e : early) {
      lcm::ReceiveBuffer b{};
      b.data = e.bytes.data();
      b.data_size = static_cast<std::uint32_t>(e.bytes.size());
      b.recv_utime = e.recv_utime;
      if (e.task == m.task) on_servo_block(&b, channel::kServoBlock, e.payload);
    }
  }

  /// A block with no task of its own open. The logger handles its servo socket before its
  /// control socket (a task end is best handled after the task's last block), so a logger that
  /// was slow to run finds a task's first blocks before its start: a few are kept (bytes and
  /// receive time) for the next task start; the rest, and blocks of finished tasks (a repair
  /// that raced the original), are counted only.
  void keep_early(const lcm::ReceiveBuffer* rb, std::size_t payload) {
    servo_outside_task_ += block_.n;
    if (early_.size() >= kEarlyBlocks || announced_.count(block_.task)) return;
    const auto* p = static_cast<const std::uint8_t*>(rb->data);
    early_.push_back({block_.task, payload, rb->recv_utime, {p, p + rb->data_size}});
  }

  /// A block of servo samples: each sample is judged on its own (new, exact copy, conflict,
  /// ...); the block is logged as it came (authenticated by its trailer) unless every sample in
  /// it is an exact copy of one held (a network duplicate, or a repair that raced the original).
  void on_servo_block(const lcm::ReceiveBuffer* rb, const std::string& channel, std::size_t size) {
    std::string why;
    if (!decode_bounded(block_, rb->data, size, config_.process.lcm.bounds, channel::kServoBlock,
                        why)) {
      decode_failed(why);
      write_task_event(rb, channel);
      return;
    }
    if (!task_file_ || block_.task != assembler_->task()) {
      keep_early(rb, size);
      return;
    }
    bool anything_but_copies = false;
    long added = 0;
    for (std::int32_t i = 0; i < block_.n; ++i) {
      const SampleFate fate = assembler_->sample(block_.samples[i]);
      anything_but_copies = anything_but_copies || fate != SampleFate::kExactDuplicate;
      added += fate == SampleFate::kNew ? 1 : 0;
    }
    if (!anything_but_copies) return;  // nothing new to log
    write_task_event(rb, channel);
    if (added > 0 && end_seen_) {
      after_end_ += added;
      if (assembler_->samples_seen() == assembler_->expected_samples()) finish_task("");
    }
  }

  void on_task_end(const ffrig_lcm::task_end_t& m) {
    if (const auto a = announced_.find(m.task); a != announced_.end()) {
      // The controller publishes a task end again when it did not see the announcement, or
      // when no theta came (the tuner may have missed it): announce the file again.
      signer_.publish(lcm_, channel::kTaskFile, a->second);
      ++reannounced_;
      return;
    }
    if (!task_file_ || assembler_->task() != m.task) {
      // The task start was lost: ask for it (and the end) again, at most every repair_interval.
      const std::int64_t now = monotonic_ns();
      if (now >= next_start_request_ns_) {
        request_repair(m.task, true);
        next_start_request_ns_ = now + seconds_ns(config_.process.logger.repair_interval);
      }
      return;
    }
    if (end_seen_) return;  // sent again while the repair runs
    end_seen_ = true;
    assembler_->end(m);
    if (assembler_->samples_seen() == assembler_->expected_samples()) return finish_task("");
    // Stopped early: the rest was never sampled.
    if (m.status != ffrig_lcm::task_end_t::STATUS_COMPLETE) return finish_task("");
    repair_deadline_ns_ = monotonic_ns() + seconds_ns(config_.process.logger.repair_timeout);
    request_repair(m.task, false);
  }

  void request_repair(std::int64_t task, bool need_start) {
    const auto missing = need_start ? std::vector<std::pair<long, long>>{} : assembler_->missing();
    const ffrig_lcm::repair_request_t r = make_repair_request(task, missing, need_start);
    signer_.publish(lcm_, channel::kRepairRequest, r);
    ++repair_requests_;
    next_request_ns_ = monotonic_ns() + seconds_ns(config_.process.logger.repair_interval);
  }

  std::string task_name(std::int64_t task) const { return fmt::format("task_{:04d}.lcmlog", task); }

  void open_task(const ffrig_lcm::task_start_t& m) {
    task_path_ = (dir_ / task_name(m.task)).string();
    part_path_ = task_path_ + ".part";
    if (fs::exists(task_path_))
      throw IoError(
          fmt::format("{} exists already (not in {}); task {} is not logged, the "
                      "file is left as it is",
                      task_path_, index_path_, m.task));
    task_file_ = std::make_unique<lcm::LogFile>(part_path_, "w");
    if (!task_file_->good()) {
      task_file_.reset();
      throw IoError(fmt::format("cannot write {}: {}", part_path_, std::strerror(errno)));
    }
    task_events_ = 0;
    task_fnv_ = fnv1a64(nullptr, 0);
    task_write_error_.clear();
    end_seen_ = false;
    end_kept_ = false;
    after_end_ = 0;
    repair_requests_ = 0;
    assembler_ = std::make_unique<TaskAssembler>(task_path_);
    assembler_->start(m);
    heartbeat_.set_task(m.task);
    heartbeat_.set_state(state::kLoggingTask);
  }

  /// Flushes, closes and renames the task file: whole in the page cache under its final name,
  /// readable by the tuner; "" or what failed. Not yet on the disk: make_task_file_durable().
  std::string close_task_file() {
    std::string error = task_write_error_;
    FILE* fp = task_file_->getFilePtr();
    if (error.empty() && std::fflush(fp) != 0)
      error = fmt::format("write failed: {}", std::strerror(errno));
    task_file_.reset();  // fclose
    // The file goes under its final name even when damaged: the index names it, the tuner
    // refuses it (its announcement says it is not complete).
    if (::rename(part_path_.c_str(), task_path_.c_str()) != 0 && error.empty())
      error = fmt::format("cannot rename {}: {}", part_path_, std::strerror(errno));
    return error;
  }

  /// fsync of the task file and of the folder (its new name); "" or what failed. After the
  /// announcement: the tuner reads the bytes from the page cache meanwhile, and the fsyncs
  /// (milliseconds each on a busy disk) are off the path from task end to theta.
  std::string make_task_file_durable() {
    if (const std::string e = fsync_path(task_path_, false); !e.empty())
      return fmt::format("fsync failed: {}", e);
    if (const std::string e = fsync_path(dir_.string(), true); !e.empty())
      return fmt::format("fsync of the folder failed: {}", e);
    return "";
  }

  /// Closes the open task; `why` is "" when it ended whole, else why it is incomplete.
  void finish_task(const std::string& why) {
    write_kept_end();
    const std::string write_error = close_task_file();
    const auto missing = assembler_->missing();
    long n_missing = 0;
    for (const auto& [a, b] : missing) n_missing += b - a + 1;
    if (n_missing > 0) heartbeat_.count_lost(n_missing);
    // A file whose write failed is read back: its bytes are what the index must describe.
    const std::string checksum = write_error.empty() ? hex64(task_fnv_) : file_fnv1a64(task_path_);
    const auto& start = *assembler_->start_message();
    const auto& end = assembler_->end_message();
    bool complete = end && n_missing == 0 && assembler_->duplicates() == 0 && write_error.empty();
    std::string problem = write_error;
    if (problem.empty() && !why.empty()) problem = why;
    if (problem.empty() && assembler_->duplicates() > 0)
      problem =
          fmt::format("{} servo samples duplicated with other content", assembler_->duplicates());
    // A file the index would call complete and usable is first read as the tuner reads it:
    // the index and the announcement never call usable what the tuner refuses.
    std::string tuner_refusal;
    const std::int64_t check_begin_ns = monotonic_ns();
    const bool checked = complete && end->usable;
    if (checked) tuner_refusal = tuner_refuses(checksum);
    const double check_ms = static_cast<double>(monotonic_ns() - check_begin_ns) * 1e-6;
    if (!tuner_refusal.empty()) {
      complete = false;
      problem = "the tuner's reader refuses it: " + tuner_refusal;
      note_error(fmt::format("task {}: {}", start_task(), problem));
    }
    records::LoggedTask logged;
    logged.theta = start.theta;
    logged.samples = start.samples;
    logged.servo_samples = assembler_->samples_seen();
    logged.missing = n_missing;
    logged.missing_ranges.assign(missing.begin(), missing.end());
    logged.duplicates = assembler_->duplicates();
    logged.exact_duplicates = assembler_->exact_duplicates();
    logged.repaired = after_end_;
    logged.repair_requests = repair_requests_;
    logged.events = task_events_;
    logged.tuner_accepts = complete && end->usable;
    records::IndexEntry t;
    t.task = start.task;
    t.file = fs::path(task_path_).filename().string();
    t.logged = std::move(logged);
    t.complete = complete;
    t.failed = !write_error.empty();
    t.problem = problem;
    t.checksum_fnv1a64 = checksum;
    if (end) {
      t.status = end->status;
      t.usable = end->usable != 0 && tuner_refusal.empty();
      t.reason = end->reason;
    } else {
      t.usable = false;  // status none: "no task end"
      t.reason = why;
    }
    ffrig_lcm::task_file_t a{};
    a.utime = utime_now();
    a.task = start.task;
    a.path = task_path_;
    a.index = index_path_;
    a.events = task_events_;
    a.servo_samples = assembler_->samples_seen();
    a.samples = start.samples;
    a.missing = n_missing;
    a.complete = complete ? 1 : 0;
    a.checksum = checksum;
    a.failed = write_error.empty() ? 0 : 1;
    a.problem = problem;
    announced_[start.task] = a;
    signer_.publish(lcm_, channel::kTaskFile, a);
    // Off the path to theta: the disk (fsyncs) and the index (rewritten and fsynced).
    if (const std::string e = make_task_file_durable(); !e.empty()) {
      t.failed = true;
      t.problem = e;
      note_error(fmt::format("task {}: {}: {}", start.task, task_path_, e));
    }
    index_.tasks.push_back(std::move(t));
    if (const std::string e = write_index(); !e.empty()) note_error(e);
    if (!write_error.empty())
      note_error(
          fmt::format("task {}: {}: {}; reported as failed", start.task, task_path_, write_error));
    fmt::print(
        "ffrig-logger: task {} -> {} ({} events, {}/{} servo samples{}{}{}{})\n", start.task,
        task_path_, task_events_, assembler_->samples_seen(), start.samples,
        after_end_ > 0 ? fmt::format(", {} after the task end (repaired or late)", after_end_) : "",
        missing.empty() ? "" : ", missing " + describe_ranges(missing),
        checked && tuner_refusal.empty()
            ? fmt::format(", taken by the tuner's reader in {:.1f} ms", check_ms)
            : "",
        problem.empty() ? "" : "; incomplete: " + problem);
    std::fflush(stdout);
    assembler_.reset();
    end_seen_ = false;
    heartbeat_.set_state(state::kIdle);
  }

  std::int64_t start_task() const { return assembler_->start_message()->task; }

  /// "" if the tuner's reader (TaskFileReader, as ffrig-tuner --watch reads an announced file)
  /// takes the closed task file whose FNV-1a is `checksum`; else its refusal. The file is in
  /// the page cache (just written).
  std::string tuner_refuses(const std::string& checksum) {
    const auto& tc = config_.process.tuner;
    try {
      const TaskData& task = tuner_reader_.read(
          dir_.string(), task_path_, {tc.max_file_bytes, tc.read_timeout, {}}, &checksum);
      if (task.task != start_task())
        return fmt::format("it holds task {}, not {}", task.task, start_task());
      return "";
    } catch (const std::exception& e) {
      return e.what();
    }
  }

  std::string write_index() { return replace_file(index_path_, records::index_text(index_)); }

  /// A restarted logger: the session's index as it was, and the announcement of every task in
  /// it (so that a task end repeated for one of them re-announces it).
  void load_index() {
    try {
      // regular_file.hpp: a FIFO or folder named index.json is refused, not waited on.
      index_ =
          records::parse_index(read_regular_file(index_path_, std::int64_t{1} << 30), "index.json");
      for (const records::IndexEntry& t : index_.tasks) {
        ffrig_lcm::task_file_t a{};
        a.task = t.task;
        a.path = (dir_ / t.file).string();
        a.index = index_path_;
        if (t.logged) {
          a.events = t.logged->events;
          a.servo_samples = t.logged->servo_samples;
          a.samples = t.logged->samples;
          a.missing = t.logged->missing;
        }
        a.complete = t.complete ? 1 : 0;
        a.checksum = t.checksum_fnv1a64;
        a.failed = t.failed ? 1 : 0;
        a.problem = t.problem;
        announced_[a.task] = a;
      }
    } catch (const std::exception& e) {
      throw ProtocolError(
          fmt::format("{} exists but cannot be resumed ({}); move it away to start "
                      "a new session in {}",
                      index_path_, e.what(), dir_.string()));
    }
    fmt::print("ffrig-logger: resuming the session in {}: {} tasks in its index\n", dir_.string(),
               index_.tasks.size());
  }

  /// Task files left as .part by a logger that died during a task: kept, and entered in the
  /// index as incomplete (a task is never silently lost).
  void find_orphans() {
    for (const auto& e : fs::directory_iterator(dir_)) {
      const std::string name = e.path().filename().string();
      long task = -1;
      if (std::sscanf(name.c_str(), "task_%ld.lcmlog.part", &task) == 1 &&
          name == task_name(task) + ".part" && !announced_.count(task))
        orphans_.insert(task);
    }
  }

  void adopt_orphans() {
    for (const std::int64_t task : orphans_) {
      const std::string name = task_name(task) + ".part";
      ffrig_lcm::task_file_t a{};
      a.task = task;
      a.path = (dir_ / name).string();
      a.index = index_path_;
      a.problem = "the logger stopped during the task";
      a.checksum = file_fnv1a64(a.path);
      announced_[task] = a;
      records::IndexEntry t;  // no LoggedTask, no status: this logger never saw its start
      t.task = task;
      t.file = name;
      t.problem = t.reason = a.problem;
      t.checksum_fnv1a64 = a.checksum;
      index_.tasks.push_back(std::move(t));
      fmt::print(stderr, "ffrig-logger: {}: {}; entered in the index as incomplete\n", name,
                 a.problem);
    }
    if (!orphans_.empty()) {
      orphans_.clear();
      if (const std::string e = write_index(); !e.empty()) note_error(e);
    }
  }

  const LoadedConfig& config_;
  fs::path dir_;
  lcm::LCM& lcm_;
  Heartbeat& heartbeat_;
  Signer signer_;
  Verifier verifier_;
  std::string session_path_, index_path_, task_path_, part_path_;
  std::unique_ptr<lcm::LogFile> session_, task_file_;
  std::int64_t session_events_ = 0, task_events_ = 0, servo_outside_task_ = 0;
  bool session_write_failed_ = false;
  std::string task_write_error_;
  std::uint64_t task_fnv_ = 0;  // FNV-1a 64 of the task file's bytes written so far
  std::unique_ptr<TaskAssembler> assembler_;
  bool end_seen_ = false;  // the open task's end arrived; now waiting for repairs
  std::int64_t repair_deadline_ns_ = 0, next_request_ns_ = 0, next_start_request_ns_ = 0;
  long after_end_ = 0, repair_requests_ = 0, reannounced_ = 0;
  std::map<std::int64_t, ffrig_lcm::task_file_t> announced_;  // finished tasks
  std::set<std::int64_t> orphans_;  // .part files of tasks cut off by a restart of the logger
  ffrig_lcm::servo_block_t block_{};
  struct EarlyBlock {
    std::int64_t task;
    std::size_t payload;  // the LCM encoding's size (the trailer follows)
    std::int64_t recv_utime;
    std::vector<std::uint8_t> bytes;
  };
  static constexpr std::size_t kEarlyBlocks = 16;  // 1024 samples, ~77 kB
  std::vector<std::uint8_t> end_bytes_;  // the open task's end, written when the file is whole
  std::int64_t end_recv_utime_ = 0;
  bool end_kept_ = false;
  std::vector<EarlyBlock> early_;
  records::SessionIndex index_;
  AuthSettings auth_;
  TaskFileReader tuner_reader_;  // the tuner's own reader: checks a file before it is announced
};

}  // namespace

struct LoggerNode::Impl : LoggerNodeImpl {
  using LoggerNodeImpl::LoggerNodeImpl;
};

LoggerNode::LoggerNode(const LoadedConfig& config, const std::string& dir, lcm::LCM& lcm,
                       Heartbeat& heartbeat, const AuthSettings& auth)
    : impl_(std::make_unique<Impl>(config, dir, lcm, lcm, heartbeat, auth)),
      dir_(impl_->dir().string()) {}
LoggerNode::LoggerNode(const LoadedConfig& config, const std::string& dir, RigBus& bus,
                       Heartbeat& heartbeat, const AuthSettings& auth)
    : impl_(std::make_unique<Impl>(config, dir, bus.control(), bus.of(channel::kServoBlock),
                                   heartbeat, auth)),
      dir_(impl_->dir().string()) {}
LoggerNode::~LoggerNode() = default;
const std::string& LoggerNode::dir() const { return dir_; }
std::size_t LoggerNode::tasks_in_index() const { return impl_->tasks_in_index(); }
void LoggerNode::tick() noexcept { impl_->tick(); }
void LoggerNode::close(const std::string& why) { impl_->close(why); }

}  // namespace ffrig::rig
