// A finished session from its folder (session_files.hpp).
#include "session_files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <regex>
#include <vector>

#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/task_log.hpp"

namespace ffrig::view {
namespace {

/// Plays one log file; returns the last event's time [ns] (0 if none). A file that ends in a
/// damaged event (a logger killed mid-write) is played up to it, and the damage is listed.
std::int64_t play_file(const std::string& path, ViewListener& listener, ViewModel& model,
                       const rig::AuthSettings& auth) {
  std::optional<rig::LogVerifier> verifier;
  if (auth.key) verifier.emplace(*auth.key, auth.session);
  std::int64_t last_ns = 0;
  const std::vector<std::uint8_t> bytes =
      rig::read_file_bytes(path, rig::TunerFileDefaults::kMaxBytes);
  const auto visit = [&](const rig::LogEventView& e) {
    const std::string channel(e.channel, e.channel_size);
    long size = static_cast<long>(e.size);
    if (verifier) {
      std::string why;
      size = verifier->check(channel, e.data, e.size, why);
      if (size < 0) {
        model.on_bus_problem(fmt::format("{}: event {} on {} fails authentication: {}; not used",
                                         path, e.eventnum, channel, why),
                             0);
        return;
      }
    }
    last_ns = e.timestamp * 1000;
    listener.set_clock(last_ns);
    listener.deliver(e.data, static_cast<std::size_t>(size), channel);
  };
  try {
    rig::for_each_log_event(bytes, path, visit);
  } catch (const rig::LogFileError& e) {
    model.on_bus_problem(fmt::format("{} (played up to there)", e.what()), 0);
  }
  return last_ns;
}

}  // namespace

std::int64_t play_session(const std::string& dir, ViewListener& listener, ViewModel& model,
                          const rig::AuthSettings& auth) {
  namespace fs = std::filesystem;
  std::int64_t last_ns =
      play_file((fs::path(dir) / "session.lcmlog").string(), listener, model, auth);
  std::vector<std::string> tasks;
  const std::regex task_file(R"(task_[0-9]{4,}\.lcmlog)");
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), task_file))
      tasks.push_back(entry.path().string());
  std::sort(tasks.begin(), tasks.end());  // task_NNNN: the same width, so in task order
  const std::size_t from = tasks.size() > 2 ? tasks.size() - 2 : 0;
  for (std::size_t i = from; i < tasks.size(); ++i) {
    try {
      play_file(tasks[i], listener, model, auth);
    } catch (const std::exception& e) {
      model.on_bus_problem(fmt::format("{}: {}", tasks[i], e.what()), 0);
    }
  }
  listener.set_clock(last_ns);
  return last_ns;
}

}  // namespace ffrig::view
