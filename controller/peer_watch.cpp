#include "peer_watch.hpp"

#include <fmt/format.h>
#include <strings.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {
namespace {

constexpr std::int64_t kNsPerS = 1000000000;
const char* const kProcesses[3] = {"plant", "logger", "tuner"};  // by Peer

}  // namespace

void PeerWatch::on_heartbeat(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  if (ports_.verifier.accept(rb, channel) < 0) return;
  // The channel names the process; no decode (it would allocate the strings).
  const std::size_t prefix = std::strlen(channel::kHeartbeatPrefix);
  const std::size_t length = std::strlen(channel);
  for (int i = 0; i < 3; ++i) {
    const char* p = kProcesses[i];
    if (length == prefix + std::strlen(p) && strncasecmp(channel + prefix, p, std::strlen(p)) == 0)
      seen_ns_[static_cast<std::size_t>(i)] = monotonic_ns();
  }
}

bool PeerWatch::wait_for_processes() {
  const auto& config = ports_.config;
  const auto& wait_for = config.process.controller.wait_for;
  if (wait_for.empty()) return true;
  ports_.heartbeat.set_state(state::kWaitingForProcesses);
  fmt::print("ffrig-controller: waiting for {} (heartbeats on {}*)\n", fmt::join(wait_for, ", "),
             channel::kHeartbeatPrefix);
  std::fflush(stdout);
  const std::int64_t deadline =
      monotonic_ns() + seconds_ns(config.process.controller.startup_timeout);
  for (;;) {
    std::vector<std::string> missing;
    for (const std::string& p : wait_for)
      for (int i = 0; i < 3; ++i)
        if (p == kProcesses[i] && seen_ns_[static_cast<std::size_t>(i)] == 0) missing.push_back(p);
    if (missing.empty()) return true;
    if (shutdown_requested()) return false;
    if (monotonic_ns() > deadline) {
      std::vector<std::string> detail;
      for (const auto& p : missing)
        detail.push_back(fmt::format("ffrig-{} (on {})", p, heartbeat_channel(p)));
      fmt::print(stderr,
                 "ffrig-controller: no heartbeat from {} within {} s on bus {}; start it, or drop "
                 "it from [controller] wait_for in {}\n",
                 fmt::join(detail, ", "), config.process.controller.startup_timeout,
                 config.process.lcm.url, config.path);
      return false;
    }
    ports_.bus.handle_within(50'000'000);
  }
}

bool PeerWatch::wait_for_plant(std::int64_t since_ns) {
  ports_.heartbeat.set_state(state::kWaitingForPlant);
  fmt::print(stderr, "ffrig-controller: waiting for the plant to come back (heartbeat on {})\n",
             heartbeat_channel("plant"));
  std::int64_t next_note = monotonic_ns() + 5 * kNsPerS;
  while (!shutdown_requested()) {
    if (seen_ns(Peer::kPlant) > since_ns) {
      fmt::print("ffrig-controller: the plant is back\n");
      return true;
    }
    if (monotonic_ns() > next_note) {
      fmt::print(stderr, "ffrig-controller: still no plant heartbeat\n");
      next_note += 5 * kNsPerS;
    }
    ports_.bus.handle_within(50'000'000);
  }
  return false;
}

}  // namespace ffrig::rig
