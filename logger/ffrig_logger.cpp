// ffrig-logger: records the rig's channels into standard LCM log files (lcm::LogFile, readable
// by lcm-logplayer): one file per task (everything on the bus from its task start to its task
// end) and session.lcmlog (the control traffic of the whole session: task starts and ends,
// theta, decisions, refusals, announcements, heartbeats). After each task it rewrites
// index.json (theta, sample counts, missing ranges, checksum) and announces the file on
// FFRIG_TASK_FILE.
#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <ffrig_lcm/task_file_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>

#include "ffrig/config_file.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/heartbeat.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::rig {
namespace {

namespace fs = std::filesystem;

std::string expand_time(const std::string& pattern) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[512];
  const std::size_t n = std::strftime(buf, sizeof buf, pattern.c_str(), &tm);
  return n > 0 ? std::string(buf, n) : pattern;
}

class LoggerNode {
 public:
  LoggerNode(const LoadedConfig& config, const std::string& dir, lcm::LCM& lcm,
             Heartbeat& heartbeat)
      : config_(config), dir_(fs::absolute(dir)), lcm_(lcm), heartbeat_(heartbeat) {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec)
      throw ConfigError(
          fmt::format("cannot create the log folder {}: {}", dir_.string(), ec.message()));
    session_path_ = (dir_ / "session.lcmlog").string();
    session_ = std::make_unique<lcm::LogFile>(session_path_, "w");
    if (!session_->good()) throw ConfigError(fmt::format("cannot write {}", session_path_));
    index_path_ = (dir_ / "index.json").string();
    index_ = {{"dir", dir_.string()}, {"config", config.path}, {"tasks", nlohmann::json::array()}};
    write_index();
    lcm::Subscription* s = lcm_.subscribe("FFRIG_.*", &LoggerNode::on_message, this);
    s->setQueueCapacity(static_cast<int>(config.process.lcm.queue_capacity));
  }

  const fs::path& dir() const { return dir_; }

  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
    try {
      record(rb, channel);
    } catch (const std::exception& e) {
      heartbeat_.set_last_error(e.what());
      fmt::print(stderr, "ffrig-logger: error recording a message on {}: {}\n", channel, e.what());
    }
  }

  /// Closes an open task file as incomplete (shutdown) and the session log.
  void close(const std::string& why) {
    if (task_file_) finish_task(nullptr, why);
    session_.reset();
  }

 private:
  static void write(lcm::LogFile& file, const lcm::ReceiveBuffer* rb, const std::string& channel,
                    std::int64_t& eventnum) {
    lcm::LogEvent ev;
    ev.eventnum = eventnum++;
    ev.timestamp = rb->recv_utime;
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(rb->data_size);
    ev.data = rb->data;
    file.writeEvent(&ev);
  }

  bool decode_failed(const std::string& why) {
    heartbeat_.count_decode_error();
    fmt::print(stderr, "ffrig-logger: {} (logged as is)\n", why);
    return true;
  }

  void record(const lcm::ReceiveBuffer* rb, const std::string& channel) {
    heartbeat_.count_received();
    const MessageBounds& bounds = config_.process.lcm.bounds;
    std::string why;
    const bool stream = channel == channel::kServo || channel == channel::kPlantInput ||
                        channel == channel::kPlantOutput;
    if (channel == channel::kTaskStart) {
      ffrig_lcm::task_start_t m;
      if (!decode_bounded(m, rb->data, rb->data_size, bounds, channel::kTaskStart, why)) {
        decode_failed(why);
      } else {
        if (task_file_)
          finish_task(nullptr, fmt::format("task {} started before task {} ended", m.task,
                                           assembler_->task()));
        open_task(m);
      }
    }
    if (task_file_) write(*task_file_, rb, channel, task_events_);
    if (!stream && session_) write(*session_, rb, channel, session_events_);
    if (channel == channel::kServo && assembler_) {
      if (!decode_bounded(servo_, rb->data, rb->data_size, bounds, channel::kServo, why))
        decode_failed(why);
      else if (!task_file_ || servo_.task != assembler_->task())
        ++servo_outside_task_;
      else
        assembler_->sample(servo_);
    } else if (channel == channel::kServo) {
      ++servo_outside_task_;
    } else if (channel == channel::kTaskEnd && task_file_) {
      ffrig_lcm::task_end_t m;
      if (!decode_bounded(m, rb->data, rb->data_size, bounds, channel::kTaskEnd, why))
        decode_failed(why);
      else if (m.task == assembler_->task())
        finish_task(&m, "");
    }
  }

  void open_task(const ffrig_lcm::task_start_t& m) {
    task_path_ = (dir_ / fmt::format("task_{:04d}.lcmlog", m.task)).string();
    task_file_ = std::make_unique<lcm::LogFile>(task_path_, "w");
    if (!task_file_->good()) {
      task_file_.reset();
      throw ConfigError(fmt::format("cannot write {}", task_path_));
    }
    task_events_ = 0;
    assembler_ = std::make_unique<TaskAssembler>(task_path_);
    assembler_->start(m);
    heartbeat_.set_task(m.task);
    heartbeat_.set_state("logging task");
  }

  void finish_task(const ffrig_lcm::task_end_t* end, const std::string& why) {
    if (end) assembler_->end(*end);
    task_file_.reset();  // closes (flushes) the file
    const auto missing = assembler_->missing();
    long n_missing = 0;
    for (const auto& [a, b] : missing) n_missing += b - a + 1;
    if (n_missing > 0) heartbeat_.count_lost(n_missing);
    const std::string checksum = file_fnv1a64(task_path_);
    const auto& start = *assembler_->start_message();
    const bool complete = end && n_missing == 0 && assembler_->duplicates() == 0;
    nlohmann::json ranges = nlohmann::json::array();
    for (const auto& [a, b] : missing) ranges.push_back({a, b});
    nlohmann::json t = {{"task", start.task},
                        {"file", fs::path(task_path_).filename().string()},
                        {"theta", start.theta},
                        {"samples", start.samples},
                        {"servo_samples", assembler_->samples_seen()},
                        {"missing", n_missing},
                        {"missing_ranges", ranges},
                        {"duplicates", assembler_->duplicates()},
                        {"events", task_events_},
                        {"complete", complete},
                        {"checksum_fnv1a64", checksum}};
    if (end) {
      t["status"] = end->status;
      t["usable"] = end->usable != 0;
      t["reason"] = end->reason;
    } else {
      t["status"] = "no task end";
      t["usable"] = false;
      t["reason"] = why;
    }
    index_["tasks"].push_back(t);
    write_index();

    ffrig_lcm::task_file_t a;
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
    lcm_.publish(channel::kTaskFile, &a);
    fmt::print("ffrig-logger: task {} -> {} ({} events, {}/{} servo samples{}{})\n", start.task,
               task_path_, task_events_, assembler_->samples_seen(), start.samples,
               missing.empty() ? "" : ", missing " + describe_ranges(missing),
               why.empty() ? "" : "; incomplete: " + why);
    std::fflush(stdout);
    assembler_.reset();
    heartbeat_.set_state("idle");
  }

  void write_index() {
    const std::string tmp = index_path_ + ".tmp";
    {
      std::ofstream out(tmp);
      out << index_.dump(2) << "\n";
      if (!out) throw ConfigError("cannot write " + tmp);
    }
    fs::rename(tmp, index_path_);
  }

  const LoadedConfig& config_;
  fs::path dir_;
  lcm::LCM& lcm_;
  Heartbeat& heartbeat_;
  std::string session_path_, index_path_, task_path_;
  std::unique_ptr<lcm::LogFile> session_, task_file_;
  std::int64_t session_events_ = 0, task_events_ = 0, servo_outside_task_ = 0;
  std::unique_ptr<TaskAssembler> assembler_;
  ffrig_lcm::servo_sample_t servo_{};
  nlohmann::json index_;
};

int run(int argc, char** argv) {
  CLI::App app{
      "ffrig-logger: records the rig's channels into LCM log files, one per task "
      "(task_NNNN.lcmlog, playable with lcm-logplayer) plus session.lcmlog and index.json, and "
      "announces each finished task file on FFRIG_TASK_FILE."};
  std::string config_path = default_config_path();
  std::string url, dir;
  app.add_option("--config", config_path, "rig configuration (TOML)");
  app.add_option("--lcm-url", url, "LCM provider URL (default: [lcm] url, host-only ttl=0)");
  app.add_option("--dir", dir, "session folder (default: [logger] dir)");
  CLI11_PARSE(app, argc, argv);

  const LoadedConfig config = load_config(config_path);
  const std::string bus = bus_url(config.process.lcm, url);
  install_shutdown_handlers();
  raise_priority(config.process.logger.nice, "ffrig-logger");
  auto lcm = open_bus(bus);
  Heartbeat heartbeat(bus, "logger", config.process.lcm.heartbeat_period);
  LoggerNode node(config, expand_time(dir.empty() ? config.process.logger.dir : dir), *lcm,
                  heartbeat);
  heartbeat.set_state("idle");
  heartbeat.start();
  fmt::print("ffrig-logger: logging FFRIG_.* from {} into {}\n", bus, node.dir().string());
  std::fflush(stdout);
  serve_until_shutdown(*lcm, "ffrig-logger", bus);  // on an LCM failure too: close the files
  handle_ready(*lcm);
  node.close("the logger was shut down during the task");
  heartbeat.set_state("stopped");
  fmt::print("ffrig-logger: shut down, files closed\n");
  return 0;
}

}  // namespace
}  // namespace ffrig::rig

int main(int argc, char** argv) {
  return ffrig::rig::guarded_main("ffrig-logger", ffrig::rig::run, argc, argv);
}
