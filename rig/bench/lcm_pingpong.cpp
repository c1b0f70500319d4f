// ffrig-lcm-pingpong: a bare LCM round trip, the yardstick for the rig's loop, measured on the
// same bus and machine. One process echoes, the other pings with fixed-size messages (the
// rig's plant_input_t / plant_output_t with the rig's 64-byte authentication trailer, on channel
// names as long as the rig's), back to back or paced on CLOCK_MONOTONIC.
//   ffrig-lcm-pingpong echo [URL [WAIT [PORTS]]]
//   ffrig-lcm-pingpong ping COUNT PERIOD_US [URL [WAIT [PORTS]]]   (PERIOD_US 0: back to back)
// WAIT is how a process waits for the next message: "block" (plain lcm_handle, the simplest
// liblcm loop) or "poll" (ppoll on LCM's file descriptor, then lcm_handle: the rig's way, which
// lets it wait with a timeout). PORTS is "one" (ping and pong on the URL: each end also receives
// its own messages, multicast loops them back) or "own" (ping on the URL's port + 1, pong on
// + 2, as the rig's u and y: each end receives only the other's). The benchmark runs them all
// and takes the fastest as the yardstick.
// ping prints one JSON line: round trips per second, latency percentiles [us], and (paced) the
// ticks whose answer came after the next tick was due ("late", the rig's definition). At its end
// it tells the echo to stop (a message of task kStopTask), and the echo exits 0: no signal needs
// to interrupt a blocking lcm_handle, whose read liblcm reports as an error when a signal cuts it
// ("Error: lcm_handle read: Interrupted system call"). A SIGINT/SIGTERM still ends either end:
// with WAIT = poll at the next wake-up (ppoll returns EINTR, the loop sees the flag), with WAIT =
// block by the signal's default action (a plain liblcm program, no handler to return into).
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace {

using ffrig::rig::kTrailerBytes;
using ffrig::rig::monotonic_ns;

// Channel names as long as FFRIG_PLANT_U / FFRIG_PLANT_Y: the same packet sizes as the rig's.
constexpr const char* kPing = "BENCH_PLANT_U";
constexpr const char* kPong = "BENCH_PLANT_Y";

bool g_block = false;                   // WAIT = block
constexpr std::int64_t kStopTask = -2;  // the ping's last message: the echo exits

/// Waits up to `timeout_ns` for a message and handles it (block: lcm_handle, no timeout).
void wait_once(lcm::LCM& lcm, long timeout_ns) {
  if (g_block)
    lcm.handle();
  else
    ffrig::rig::handle_within(lcm, timeout_ns);
}

struct Echo {
  lcm::LCM* lcm;
  ffrig_lcm::plant_input_t in{};
  ffrig_lcm::plant_output_t out{};
  unsigned char buf[128 + kTrailerBytes]{};
  bool stop = false;
  void on(const lcm::ReceiveBuffer* rb, const std::string&) {
    if (in.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
    if (in.task == kStopTask) {
      stop = true;
      return;
    }
    out.task = in.task;
    out.k = in.k;
    out.y = in.u;
    const int n = out.encode(buf, 0, sizeof buf);
    lcm->publish(kPong, buf, static_cast<unsigned>(n) + kTrailerBytes);
  }
};

struct Ping {
  ffrig_lcm::plant_output_t out{};
  long expect = -1;
  bool got = false;
  void on(const lcm::ReceiveBuffer* rb, const std::string&) {
    if (out.decode(rb->data, 0, static_cast<int>(rb->data_size)) >= 0 && out.k == expect)
      got = true;
  }
};

constexpr const char* kUsage =
    "usage: ffrig-lcm-pingpong echo [URL [block|poll [one|own]]]\n"
    "       ffrig-lcm-pingpong ping COUNT PERIOD_US [URL [block|poll [one|own]]]\n"
    "A bare LCM round trip, the yardstick for the rig's loop (scripts/bench_rig.sh runs it).\n"
    "  echo       answers every ping\n"
    "  ping       sends COUNT pings, back to back (PERIOD_US 0) or one every PERIOD_US [us],\n"
    "             and prints one JSON line: round trips per second, latency percentiles [us],\n"
    "             lost and late round trips\n"
    "  URL        LCM provider (default udpm://239.255.76.67:7667?ttl=0)\n"
    "  block|poll how to wait: lcm_handle, or ppoll then lcm_handle as the rig does (default)\n"
    "  one|own    ping and pong on the URL's port, or on port + 1 and + 2 as the rig's u and y\n";

// A whole non-negative number, or -1.
long count_arg(const char* text) {
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  return end != text && *end == '\0' && v >= 0 ? v : -1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "--help" || mode == "-h") {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if ((mode != "echo" && mode != "ping") ||
      (mode == "ping" && (argc < 4 || count_arg(argv[2]) < 0 || count_arg(argv[3]) < 0))) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const int url_arg = mode == "echo" ? 2 : 4;
  const std::string url = ffrig::rig::provider_url(
      argc > url_arg ? argv[url_arg] : "udpm://239.255.76.67:7667?ttl=0", 4 << 20);
  g_block = argc > url_arg + 1 && std::string(argv[url_arg + 1]) == "block";
  const bool own_ports = argc > url_arg + 2 && std::string(argv[url_arg + 2]) == "own";
  // `lcm` receives, `out` sends (the same instance on one port).
  const std::string in_url = !own_ports ? url
                             : mode == "echo"
                                 ? ffrig::rig::channel_url(url, ffrig::rig::channel::kPlantInput)
                                 : ffrig::rig::channel_url(url, ffrig::rig::channel::kPlantOutput);
  const std::string out_url = !own_ports ? url
                              : mode == "echo"
                                  ? ffrig::rig::channel_url(url, ffrig::rig::channel::kPlantOutput)
                                  : ffrig::rig::channel_url(url, ffrig::rig::channel::kPlantInput);
  lcm::LCM lcm(in_url);
  if (!lcm.good()) return 3;
  std::unique_ptr<lcm::LCM> own_out;
  if (out_url != in_url) own_out = std::make_unique<lcm::LCM>(out_url);
  lcm::LCM& out = own_out ? *own_out : lcm;
  if (!out.good()) return 3;
  if (!g_block) ffrig::rig::install_shutdown_handlers();
  if (mode == "echo") {
    Echo echo{&out, {}, {}, {}, false};
    lcm.subscribe(kPing, &Echo::on, &echo)->setQueueCapacity(100000);
    while (!echo.stop && !ffrig::rig::shutdown_requested()) wait_once(lcm, 100'000'000);
    return 0;
  }
  const long count = count_arg(argv[2]);
  const long period_ns = count_arg(argv[3]) * 1000;
  Ping ping;
  lcm.subscribe(kPong, &Ping::on, &ping)->setQueueCapacity(100000);
  ffrig_lcm::plant_input_t in{};
  unsigned char buf[128 + kTrailerBytes]{};
  auto send = [&] {
    out.publish(kPing, buf, static_cast<unsigned>(in.encode(buf, 0, sizeof buf)) + kTrailerBytes);
  };
  // Wait for the echo to answer (up to 10 s: it may still be starting): a ping every 100 ms
  // until one is answered. Each wait lasts its 100 ms whatever else arrives (on one port the
  // ping's own messages loop back to it), and never blocks: a lost ping is asked again.
  for (int i = 0; i < 100 && !ping.got; ++i) {
    ping.expect = -1 - i;
    in.k = ping.expect;
    send();
    const long until = monotonic_ns() + 100'000'000;
    for (long now = monotonic_ns(); !ping.got && now < until; now = monotonic_ns())
      ffrig::rig::handle_within(lcm, until - now);
  }
  if (!ping.got) return 4;
  std::vector<long> rtt;
  rtt.reserve(static_cast<std::size_t>(count));
  long lost = 0, late = 0;
  const long t0 = monotonic_ns() + 1'000'000;
  for (long k = 0; k < count; ++k) {
    if (period_ns > 0) {
      const long t = t0 + k * period_ns;
      timespec ts{t / 1000000000, t % 1000000000};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
    ping.expect = k;
    ping.got = false;
    in.k = k;
    const long sent = monotonic_ns();
    send();
    while (!ping.got && monotonic_ns() - sent < 200'000'000)
      wait_once(lcm, 200'000'000 - (monotonic_ns() - sent));
    const long received = monotonic_ns();
    if (ping.got)
      rtt.push_back(received - sent);
    else
      ++lost;
    // The rig's late tick: the answer came after the next tick was due. A late tick's successor
    // fires at once (absolute schedule), as in the rig's realtime clock.
    if (period_ns > 0 && (!ping.got || received > t0 + (k + 1) * period_ns)) ++late;
  }
  const double total_s = static_cast<double>(monotonic_ns() - t0) / 1e9;
  // The echo's stop, three times (UDP: one may be lost; the bench then ends it by a signal).
  in.task = kStopTask;
  for (int i = 0; i < 3; ++i) send();
  std::sort(rtt.begin(), rtt.end());
  auto pct = [&](double p) {
    return rtt.empty() ? -1.0
                       : static_cast<double>(rtt[std::min(
                             rtt.size() - 1, static_cast<std::size_t>(p / 100 * rtt.size()))]) /
                             1000.0;
  };
  long over = 0;
  const long limit = period_ns > 0 ? period_ns - 50'000 : 450'000;
  for (long v : rtt) over += v > limit;
  std::printf(
      "{\"count\": %ld, \"period_us\": %ld, \"round_trips_per_s\": %.1f, \"p50_us\": %.1f, "
      "\"p99_us\": %.1f, \"p999_us\": %.1f, \"max_us\": %.1f, \"over_limit\": %ld, \"limit_us\": "
      "%.0f, \"lost\": %ld, \"late\": %ld}\n",
      count, period_ns / 1000, static_cast<double>(rtt.size()) / total_s, pct(50), pct(99),
      pct(99.9), rtt.empty() ? -1.0 : rtt.back() / 1000.0, over, limit / 1000.0, lost, late);
  return 0;
}
