#include "ffrig/lab/session_log.hpp"
#include "ffrig/rig/settings.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "ffrig/rig/task_log.hpp"

namespace ffrig::lab {
namespace {

template <class M>
std::optional<M> decode(const std::uint8_t* data, std::size_t size,
                        const rig::MessageBounds& bounds, const std::string& channel,
                        const std::string& where, std::vector<std::string>& problems) {
  M m;
  std::string why;
  if (rig::decode_bounded(m, data, size, bounds, channel.c_str(), why)) return m;
  problems.push_back(fmt::format("{}: {}", where, why));
  return std::nullopt;
}

}  // namespace

void SessionMessages::add(const std::string& channel, const std::uint8_t* data, std::size_t size,
                          const rig::MessageBounds& bounds, const std::string& where) {
  namespace ch = rig::channel;
  if (channel == ch::kTaskStart) {
    if (auto m = decode<ffrig_lcm::task_start_t>(data, size, bounds, channel, where, problems))
      starts[m->task] = std::move(*m);
  } else if (channel == ch::kTaskEnd) {
    if (auto m = decode<ffrig_lcm::task_end_t>(data, size, bounds, channel, where, problems))
      ends[m->task] = std::move(*m);
  } else if (channel == ch::kTheta) {
    if (auto m = decode<ffrig_lcm::theta_update_t>(data, size, bounds, channel, where, problems))
      updates[m->second_task >= 0 ? m->second_task : m->task] = std::move(*m);
  } else if (channel == ch::kTunerRefusal) {
    if (auto m = decode<ffrig_lcm::tuner_refusal_t>(data, size, bounds, channel, where, problems))
      refusals[m->task] = std::move(*m);
  } else if (channel == ch::kTaskFile) {
    if (auto m = decode<ffrig_lcm::task_file_t>(data, size, bounds, channel, where, problems))
      task_files[m->task] = std::move(*m);
  } else if (channel == ch::kThetaDecision) {
    if (auto m = decode<ffrig_lcm::theta_decision_t>(data, size, bounds, channel, where, problems))
      decisions.push_back(std::move(*m));
  } else if (channel.rfind(ch::kHeartbeatPrefix, 0) == 0) {
    if (auto m = decode<ffrig_lcm::heartbeat_t>(data, size, bounds, channel, where, problems))
      heartbeats.push_back(std::move(*m));
  } else if (channel == ch::kSessionEnd) {
    if (auto m = decode<ffrig_lcm::session_end_t>(data, size, bounds, channel, where, problems))
      end = std::move(*m);
  }
}

std::string task_file_of(const SessionMessages& log, std::int64_t id, const std::string& dir) {
  namespace fs = std::filesystem;
  if (const auto f = log.task_files.find(id); f != log.task_files.end())
    return (fs::path(dir) / fs::path(f->second.path).filename()).string();
  const fs::path guess = fs::path(dir) / fmt::format("task_{:04d}.lcmlog", id);
  return fs::exists(guess) ? guess.string() : "";
}

SessionMessages read_session_log(const std::string& path, const rig::MessageBounds& bounds,
                                 const rig::AuthSettings* auth) {
  SessionMessages s;
  std::optional<rig::LogVerifier> verifier;
  if (auth && auth->key) verifier.emplace(*auth->key, auth->session);
  for (const rig::LogEvent& e : rig::read_log_file(path)) {
    const std::string where =
        fmt::format("{}: event {} at offset {} on {}", path, e.eventnum, e.offset, e.channel);
    std::size_t size = e.data.size();
    if (verifier) {
      std::string why;
      const long payload = verifier->check(e.channel, e.data, why);
      if (payload < 0) {
        s.problems.push_back(fmt::format("{}: fails authentication: {}; not used", where, why));
        continue;
      }
      size = static_cast<std::size_t>(payload);
    }
    s.add(e.channel, e.data.data(), size, bounds, where);
  }
  return s;
}

}  // namespace ffrig::lab
