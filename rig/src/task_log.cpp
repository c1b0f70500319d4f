#include "ffrig/rig/task_log.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/fnv1a.hpp"
#include "ffrig/rig/settings.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "ffrig/regular_file.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"

namespace ffrig::rig {
namespace {

constexpr std::uint32_t kSyncWord = 0xEDA1DA01;
constexpr std::size_t kHeaderSize = kLogEventHeaderBytes;

std::uint64_t big_endian(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

std::vector<std::uint8_t> read_file_bytes(const std::string& path, std::int64_t max_bytes) {
  // A regular file or nothing (regular_file.hpp): a FIFO does not block, a folder or a device
  // is named as what it is.
  try {
    RegularFile file(path);
    if (file.size() > max_bytes)
      throw LogFileError(fmt::format("{}: {} bytes, more than the {} a task file may have", path,
                                     file.size(), max_bytes));
    return file.read_all_bytes(max_bytes);
  } catch (const FileError& e) {
    throw LogFileError(e.what());
  }
}

std::vector<LogEvent> read_log_file(const std::string& path) {
  return parse_log_bytes(read_file_bytes(path, TunerFileDefaults::kMaxBytes), path);
}

std::size_t log_event_at(const std::uint8_t* p, std::size_t offset, std::size_t file_size,
                         std::size_t count, const std::string& path, LogEventView& e) {
  const std::size_t left = file_size - offset;
  if (left < kHeaderSize)
    throw LogFileError(fmt::format(
        "{}: truncated: {} bytes at offset {} after event {} are too few for an event header "
        "({} bytes)",
        path, left, offset, count, kHeaderSize));
  if (big_endian(p, 4) != kSyncWord)
    throw LogFileError(fmt::format(
        "{}: not an LCM log file or corrupt: no event sync word 0xEDA1DA01 at offset {} "
        "(after {} good events)",
        path, offset, count));
  e.offset = static_cast<std::int64_t>(offset);
  e.eventnum = static_cast<std::int64_t>(big_endian(p + 4, 8));
  e.timestamp = static_cast<std::int64_t>(big_endian(p + 12, 8));
  const auto channel_len = static_cast<std::int32_t>(big_endian(p + 20, 4));
  const auto data_len = static_cast<std::int32_t>(big_endian(p + 24, 4));
  if (channel_len <= 0 || channel_len > 1024 || data_len < 0)
    throw LogFileError(
        fmt::format("{}: corrupt event header at offset {}: channel length {}, data length {}",
                    path, offset, channel_len, data_len));
  const std::size_t need =
      kHeaderSize + static_cast<std::size_t>(channel_len) + static_cast<std::size_t>(data_len);
  if (left < need)
    throw LogFileError(
        fmt::format("{}: truncated: event {} at offset {} needs {} bytes, the file has {} left",
                    path, count, offset, need, left));
  e.channel = reinterpret_cast<const char*>(p + kHeaderSize);
  e.channel_size = static_cast<std::size_t>(channel_len);
  e.data = p + kHeaderSize + channel_len;
  e.size = static_cast<std::size_t>(data_len);
  return need;
}

std::uint64_t fnv1a64_log_event(std::uint64_t h, std::int64_t eventnum, std::int64_t timestamp,
                                const std::string& channel, const void* data, std::size_t size) {
  std::uint8_t header[kHeaderSize];
  auto put = [&](std::size_t at, std::uint64_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i, v >>= 8)
      header[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v);
  };
  put(0, kSyncWord, 4);
  put(4, static_cast<std::uint64_t>(eventnum), 8);
  put(12, static_cast<std::uint64_t>(timestamp), 8);
  put(20, channel.size(), 4);
  put(24, size, 4);
  h = fnv1a64(header, sizeof header, h);
  h = fnv1a64(channel.data(), channel.size(), h);
  return fnv1a64(data, size, h);
}

void for_each_log_event(const std::vector<std::uint8_t>& bytes, const std::string& path,
                        const std::function<void(const LogEventView&)>& visit) {
  if (bytes.empty()) throw LogFileError(fmt::format("{}: the file is empty", path));
  std::size_t pos = 0, count = 0;
  while (pos < bytes.size()) {
    LogEventView e;
    pos += log_event_at(bytes.data() + pos, pos, bytes.size(), count, path, e);
    visit(e);
    ++count;
  }
}

std::vector<LogEvent> parse_log_bytes(const std::vector<std::uint8_t>& bytes,
                                      const std::string& path) {
  std::vector<LogEvent> events;
  for_each_log_event(bytes, path, [&](const LogEventView& v) {
    LogEvent e;
    e.offset = v.offset;
    e.eventnum = v.eventnum;
    e.timestamp = v.timestamp;
    e.channel.assign(v.channel, v.channel_size);
    e.data.assign(v.data, v.data + v.size);
    events.push_back(std::move(e));
  });
  return events;
}

std::vector<std::pair<long, long>> missing_ranges(const std::vector<std::uint8_t>& seen) {
  std::vector<std::pair<long, long>> out;
  const long n = static_cast<long>(seen.size());
  for (long k = 0; k < n; ++k) {
    if (seen[static_cast<std::size_t>(k)]) continue;
    long last = k;
    while (last + 1 < n && !seen[static_cast<std::size_t>(last + 1)]) ++last;
    out.emplace_back(k, last);
    k = last;
  }
  return out;
}

std::string describe_ranges(const std::vector<std::pair<long, long>>& ranges, std::size_t limit) {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < ranges.size() && i < limit; ++i) {
    const auto& [a, b] = ranges[i];
    parts.push_back(a == b ? fmt::format("{}", a) : fmt::format("{}..{}", a, b));
  }
  std::string s = "k = " + fmt::format("{}", fmt::join(parts, ", "));
  if (ranges.size() > limit) s += fmt::format(" and {} more ranges", ranges.size() - limit);
  return s;
}

void TaskAssembler::start(const ffrig_lcm::task_start_t& m) {
  if (start_) {
    problem(fmt::format("a second task start (task {}) arrived for task {}", m.task, start_->task));
    return;
  }
  if (m.samples > max_samples_) {  // the buffers below are sized by it
    task_hint_ = m.task;
    problem(fmt::format("the task start claims samples = {}, more than [lcm] max_samples = {}",
                        m.samples, max_samples_));
    return;
  }
  start_ = m;
  const auto n = static_cast<std::size_t>(std::max<std::int64_t>(m.samples, 0));
  data_.task = m.task;
  data_.theta = to_vector(m.theta);
  data_.r.assign(n, 0.0);
  data_.u.assign(n, 0.0);
  data_.y.assign(n, 0.0);
  data_.e.assign(n, 0.0);
  if (keep_input_split_) {
    u_ff_.assign(n, 0.0);
    u_fb_.assign(n, 0.0);
  }
  seen_.assign(n, 0);
  fingerprint_.assign(n, 0);
}

namespace {

/// Every field of a servo sample, bit for bit (the encoded message is exactly these fields),
/// folded into 64 bits a word at a time: FNV-1a's xor-multiply step on 64-bit words instead of
/// bytes, 8 multiplies a sample instead of 57 (byte-wise it was ~0.4 ms of the tuner's read at
/// N = 6000). It only tells an exact copy from a conflicting one of a sample already held, and
/// is never stored or compared across processes; what reaches it has passed the tag check.
std::uint64_t sample_fingerprint(const ffrig_lcm::servo_sample_t& s) {
  constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto fold = [&h](std::uint64_t w) { h = (h ^ w) * kPrime; };
  auto bits = [](double v) {
    std::uint64_t w;
    std::memcpy(&w, &v, sizeof w);
    return w;
  };
  fold(static_cast<std::uint64_t>(s.utime));
  for (const double v : {s.r, s.u_ff, s.u_fb, s.u, s.y, s.e}) fold(bits(v));
  fold(static_cast<std::uint8_t>(s.late));
  return h;
}

}  // namespace

SampleFate TaskAssembler::sample(const ffrig_lcm::servo_sample_t& s) {
  if (!start_) {
    // Samples before the start are kept aside by nobody: the task is incomplete anyway.
    task_hint_ = s.task;
    ++foreign_;
    return SampleFate::kForeign;
  }
  if (s.task != start_->task) {
    ++foreign_;
    return SampleFate::kForeign;
  }
  if (s.k < 0 || s.k >= static_cast<std::int64_t>(seen_.size())) {
    ++out_of_range_;
    return SampleFate::kOutOfRange;
  }
  const auto k = static_cast<std::size_t>(s.k);
  const std::uint64_t h = sample_fingerprint(s);
  if (seen_[k]) {
    if (fingerprint_[k] == h) {
      ++exact_duplicates_;
      return SampleFate::kExactDuplicate;
    }
    duplicates_.push_back(static_cast<long>(s.k));
    return SampleFate::kConflict;
  }
  fingerprint_[k] = h;
  seen_[k] = 1;
  ++seen_count_;
  data_.r[k] = s.r;
  data_.u[k] = s.u;
  data_.y[k] = s.y;
  data_.e[k] = s.e;
  if (keep_input_split_) {
    u_ff_[k] = s.u_ff;
    u_fb_[k] = s.u_fb;
  }
  return SampleFate::kNew;
}

void TaskAssembler::end(const ffrig_lcm::task_end_t& m) {
  if (start_ && m.task != start_->task) {
    problem(fmt::format("the task end is for task {}, not {}", m.task, start_->task));
    return;
  }
  end_ = m;
}

void TaskAssembler::restart(std::string source) {
  source_ = std::move(source);
  start_.reset();
  end_.reset();
  task_hint_ = -1;
  seen_.clear();
  seen_count_ = 0;
  exact_duplicates_ = 0;
  duplicates_.clear();
  out_of_range_ = 0;
  foreign_ = 0;
  problems_.clear();
}

void TaskAssembler::reserve(std::size_t n) {
  for (auto* v : {&data_.r, &data_.u, &data_.y, &data_.e}) v->assign(n, 0.0);
  if (keep_input_split_) {
    u_ff_.assign(n, 0.0);
    u_fb_.assign(n, 0.0);
  }
  seen_.assign(n, 0);
  fingerprint_.assign(n, 0);
  seen_.clear();  // capacity kept: no task is held
}

TaskData TaskAssembler::take(const RigConfig& config) const {
  check(config);
  return data_;
}

void TaskAssembler::take_into(const RigConfig& config, TaskData& out) {
  check(config);
  out.task = data_.task;
  out.theta.swap(data_.theta);
  out.r.swap(data_.r);
  out.u.swap(data_.u);
  out.y.swap(data_.y);
  out.e.swap(data_.e);
}

void TaskAssembler::check(const RigConfig& config) const {
  const std::int64_t id = task();
  auto refuse = [&](const std::string& what) {
    return TaskRefused(id, fmt::format("{}: task {}: {}; no update computed", source_, id, what));
  };
  if (!start_)
    throw refuse(fmt::format("no task start on {} ({} servo samples without one)",
                             channel::kTaskStart, foreign_));
  if (!problems_.empty()) throw refuse(fmt::format("{}", fmt::join(problems_, "; ")));
  if (end_ && !end_->usable)
    throw refuse(
        fmt::format("the controller marked it unusable for tuning: {} ({} of {} servo "
                    "samples logged)",
                    end_->reason, seen_count_, seen_.size()));
  const auto missing = missing_ranges(seen_);
  if (!missing.empty() || !duplicates_.empty() || out_of_range_ > 0) {
    long n_missing = 0;
    for (const auto& [a, b] : missing) n_missing += b - a + 1;
    std::string what = fmt::format("{} of {} servo samples missing", n_missing, seen_.size());
    if (!missing.empty()) what += " (" + describe_ranges(missing) + ")";
    if (!duplicates_.empty()) {
      std::vector<long> d(duplicates_.begin(),
                          duplicates_.begin() + std::min<std::size_t>(duplicates_.size(), 20));
      what += fmt::format(", {} duplicated with other content (k = {}{})", duplicates_.size(),
                          fmt::join(d, ", "), duplicates_.size() > 20 ? ", ..." : "");
    }
    if (out_of_range_ > 0) what += fmt::format(", {} with k outside 0..N-1", out_of_range_);
    throw refuse(what);
  }
  if (!end_)
    throw refuse(
        fmt::format("no task end on {} (the log or stream is cut off)", channel::kTaskEnd));
  if (const std::string b = basis_mismatch(*start_, config.basis); !b.empty())
    throw refuse("basis differs from this config: " + b);
  if (reference_fingerprint(data_.r) != start_->reference_fnv)
    throw refuse("the servo samples' r(k) differ from the reference the task start announced");
}

TaskFileDecoder::TaskFileDecoder(const MessageBounds& bounds, const AuthSettings* auth,
                                 bool keep_input_split)
    : bounds_(bounds), auth_(auth), assembler_("", bounds.max_samples, keep_input_split) {}

void TaskFileDecoder::restart(const std::string& path) {
  path_ = path;
  assembler_.restart(path);
  verifier_.reset();
  if (auth_ && auth_->key) verifier_.emplace(*auth_->key, auth_->session);
  events_ = 0;
}

void TaskFileDecoder::event(const LogEventView& e) {
  ++events_;
  name_.assign(e.channel, e.channel_size);
  std::size_t size = e.size;
  if (verifier_) {
    const long payload = verifier_->check(name_, e.data, e.size, why_);
    if (payload < 0) refuse_unauthentic(e);
    size = static_cast<std::size_t>(payload);
  }
  decode_event(e, size);
}

void TaskFileDecoder::refuse_unauthentic(const LogEventView& e) const {
  throw LogFileError(
      fmt::format("{}: event {} at offset {} on {} fails authentication: {}; the file is not used",
                  path_, e.eventnum, e.offset, name_, why_));
}

void TaskFileDecoder::decode_event(const LogEventView& e, std::size_t size) {
  // Every length field is checked on the raw bytes before decode() allocates from it.
  auto take = [&](auto& m, const char* channel, auto&& use) {
    if (decode_bounded(m, e.data, size, bounds_, channel, why_))
      use(m);
    else
      assembler_.problem(fmt::format("event {} at offset {}: {}", e.eventnum, e.offset, why_));
  };
  if (name_ == channel::kServoBlock) {
    take(block_, channel::kServoBlock, [&](const auto& m) {
      for (std::int32_t i = 0; i < m.n; ++i) assembler_.sample(m.samples[i]);
    });
  } else if (name_ == channel::kServo) {
    take(servo_, channel::kServo, [&](const auto& m) { assembler_.sample(m); });
  } else if (name_ == channel::kTaskStart) {
    ffrig_lcm::task_start_t m{};
    take(m, channel::kTaskStart, [&](const auto& d) { assembler_.start(d); });
  } else if (name_ == channel::kTaskEnd) {
    ffrig_lcm::task_end_t m{};
    take(m, channel::kTaskEnd, [&](const auto& d) { assembler_.end(d); });
  }
}

void TaskFileDecoder::check_holds_a_task() const {
  if (events_ == 0 || (!assembler_.started() && assembler_.samples_seen() == 0)) {
    if (!assembler_.problems().empty())  // e.g. a task start refused for its lengths
      throw LogFileError(fmt::format("{}: {}", path_, fmt::join(assembler_.problems(), "; ")));
    throw LogFileError(fmt::format("{}: holds no task: no {} and no {} or {} events", path_,
                                   channel::kTaskStart, channel::kServoBlock, channel::kServo));
  }
}

void TaskFileDecoder::take(const RigConfig& config, TaskData& out) {
  check_holds_a_task();
  assembler_.take_into(config, out);
}

namespace {

// The plain reference: the whole file's bytes, event by event (TaskFileReader streams instead).
TaskWithInputSplit task_from_bytes(const std::vector<std::uint8_t>& bytes, const std::string& path,
                                   const RigConfig& config, const MessageBounds& bounds,
                                   const AuthSettings* auth, bool keep_input_split) {
  TaskFileDecoder d(bounds, auth, keep_input_split);
  d.restart(path);
  for_each_log_event(bytes, path, [&](const LogEventView& e) { d.event(e); });
  TaskWithInputSplit out;
  d.take(config, out.data);
  out.u_ff = d.u_ff();
  out.u_fb = d.u_fb();
  return out;
}

}  // namespace

TaskData task_from_log_bytes(const std::vector<std::uint8_t>& bytes, const std::string& path,
                             const RigConfig& config, const MessageBounds& bounds,
                             const AuthSettings* auth) {
  return task_from_bytes(bytes, path, config, bounds, auth, false).data;
}

TaskData read_task_file(const std::string& path, const RigConfig& config,
                        const MessageBounds& bounds, const AuthSettings* auth) {
  return task_from_log_bytes(read_file_bytes(path, TunerFileDefaults::kMaxBytes), path, config,
                             bounds, auth);
}

TaskWithInputSplit read_task_file_with_input_split(const std::string& path, const RigConfig& config,
                                                   const MessageBounds& bounds,
                                                   const AuthSettings* auth) {
  return task_from_bytes(read_file_bytes(path, TunerFileDefaults::kMaxBytes), path, config, bounds,
                         auth, true);
}

}  // namespace ffrig::rig
