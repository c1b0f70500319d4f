#include "ffrig/import/task_file_writer.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/settings.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::import {
namespace {

// Appends each message as one sealed event, as the logger records authenticated traffic.
class SealedLog {
 public:
  SealedLog(const std::string& path, const rig::AuthSettings& auth)
      : path_(path), file_(path, "w"), signer_(auth) {
    if (!file_.good())
      throw ImportError(fmt::format("{}: cannot write: {}", path, std::strerror(errno)));
  }

  template <class Message>
  void put(const char* channel, const Message& m, std::int64_t timestamp_us) {
    const int size = m.getEncodedSize();
    buf_.resize(static_cast<std::size_t>(size) + rig::kTrailerBytes);
    const int n = m.encode(buf_.data(), 0, size);
    if (n < 0) throw ImportError(fmt::format("{}: cannot encode a {} message", path_, channel));
    const std::size_t sealed =
        signer_.seal(channel, buf_.data(), static_cast<std::size_t>(n), buf_.size());
    lcm::LogEvent ev;
    ev.eventnum = events_++;
    ev.timestamp = timestamp_us;
    ev.channel = channel;
    ev.datalen = static_cast<std::int32_t>(sealed);
    ev.data = buf_.data();
    if (file_.writeEvent(&ev) != 0 || std::ferror(file_.getFilePtr()))
      throw ImportError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
  }

  /// Flushes and fsyncs; the file is closed by the destructor.
  void finish() {
    FILE* fp = file_.getFilePtr();
    if (std::fflush(fp) != 0 || ::fsync(fileno(fp)) != 0)
      throw ImportError(fmt::format("{}: write failed: {}", path_, std::strerror(errno)));
  }

 private:
  std::string path_;
  lcm::LogFile file_;
  rig::Signer signer_;
  std::vector<std::uint8_t> buf_;
  std::int64_t events_ = 0;
};

void write_events(const std::string& path, const ImportedTask& task, const RigConfig& config,
                  const rig::AuthSettings& auth, const std::string& source,
                  const rig::MessageBounds& bounds) {
  const TaskData& d = task.data;
  const std::size_t n = d.samples();
  // Event and message times: now for the task start, then one Ts a sample (lcm-logplayer
  // replays at the recording's pace).
  const std::int64_t t0 = std::chrono::duration_cast<std::chrono::microseconds>(
                              std::chrono::system_clock::now().time_since_epoch())
                              .count();
  auto at = [&](double seconds) {
    return t0 + static_cast<std::int64_t>(std::llround(seconds * 1e6));
  };

  ffrig_lcm::task_start_t start = rig::make_task_start(config, "imported", d.task, d.theta, d.r);
  start.utime = t0;
  start.Ts = task.Ts;
  start.reference = task.reference_text + "; imported from " + source;
  // A string the readers would refuse as too long (a long path) is cut, not the file refused.
  const auto max_text =
      static_cast<std::size_t>(std::max<std::int64_t>(bounds.max_string_bytes, 4) - 4);
  if (start.reference.size() > max_text)
    start.reference = start.reference.substr(0, max_text) + "...";
  SealedLog log(path, auth);
  log.put(rig::channel::kTaskStart, start, t0);

  ffrig_lcm::servo_sample_t s{};
  s.task = d.task;
  long double sum_e2 = 0;
  for (std::size_t k = 0; k < n; ++k) {
    s.utime = at(static_cast<double>(k + 1) * task.Ts);
    s.k = static_cast<std::int64_t>(k);
    s.r = d.r[k];
    s.u_ff = 0;  // not recorded: the estimators use r, y and e only
    s.u_fb = 0;
    s.u = d.u[k];
    s.y = d.y[k];
    s.e = d.e[k];
    s.late = 0;
    sum_e2 += static_cast<long double>(s.e) * s.e;
    log.put(rig::channel::kServo, s, s.utime);
  }

  ffrig_lcm::task_end_t end{};
  end.utime = at(static_cast<double>(n + 1) * task.Ts);
  end.task = d.task;
  end.n_theta = static_cast<std::int32_t>(d.theta.size());
  end.theta = rig::to_std(d.theta);
  end.samples = end.samples_sent = end.samples_closed = static_cast<std::int64_t>(n);
  end.status = 0;
  end.usable = 1;
  end.error_rms = static_cast<double>(std::sqrt(sum_e2 / static_cast<long double>(n)));
  end.duration_s = static_cast<double>(n) * task.Ts;
  log.put(rig::channel::kTaskEnd, end, end.utime);
  log.finish();
}

}  // namespace

void write_task_file(const std::string& path, const ImportedTask& task, const RigConfig& config,
                     const rig::AuthSettings& auth, const std::string& source,
                     const rig::MessageBounds& bounds) {
  const std::string part = path + ".part";
  try {
    write_events(part, task, config, auth, source, bounds);
    // Read back as the tuner reads a task file: what is renamed into place is accepted there.
    const TaskData back = rig::read_task_file(part, config, bounds, &auth);
    if (back.r != task.data.r || back.y != task.data.y || back.e != task.data.e ||
        back.theta != task.data.theta)
      throw ImportError(
          fmt::format("{}: the task file read back differs from the data written", part));
  } catch (const rig::LogFileError& e) {
    std::remove(part.c_str());
    throw ImportError(
        fmt::format("the task file written is not one the tuner accepts: {}", e.what()));
  } catch (const rig::TaskRefused& e) {
    std::remove(part.c_str());
    throw ImportError(
        fmt::format("the task file written is not one the tuner accepts: {}", e.what()));
  } catch (...) {
    std::remove(part.c_str());
    throw;
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(part.c_str());
    throw ImportError(fmt::format("{}: cannot rename {} to it: {}", path, part, why));
  }
  // The folder's entry too, as the logger does.
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace ffrig::import
