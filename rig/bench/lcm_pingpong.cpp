// ffrig-lcm-pingpong: a bare LCM round trip, the yardstick for the rig's loop, measured on the
// same bus and machine. One process echoes, the other pings with fixed-size messages (the
// rig's plant_input_t / plant_output_t), back to back or paced on CLOCK_MONOTONIC.
//   ffrig-lcm-pingpong echo [URL]
//   ffrig-lcm-pingpong ping COUNT PERIOD_US [URL]   (PERIOD_US 0: back to back)
// ping prints one JSON line: round trips per second, latency percentiles [us], and (paced) the
// ticks whose answer came after the next tick was due ("late", the rig's definition).
#include <ffrig_lcm/plant_input_t.hpp>
#include <ffrig_lcm/plant_output_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ffrig/rig/bus.hpp"

namespace {

using ffrig::rig::monotonic_ns;

struct Echo {
  lcm::LCM* lcm;
  ffrig_lcm::plant_input_t in{};
  ffrig_lcm::plant_output_t out{};
  unsigned char buf[128];
  void on(const lcm::ReceiveBuffer* rb, const std::string&) {
    if (in.decode(rb->data, 0, static_cast<int>(rb->data_size)) < 0) return;
    out.task = in.task;
    out.k = in.k;
    out.y = in.u;
    const int n = out.encode(buf, 0, sizeof buf);
    lcm->publish("PING_Y", buf, static_cast<unsigned>(n));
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: ffrig-lcm-pingpong echo [URL] | ping COUNT PERIOD_US [URL]\n");
    return 2;
  }
  const std::string mode = argv[1];
  const int url_arg = mode == "echo" ? 2 : 4;
  const std::string url = ffrig::rig::provider_url(
      argc > url_arg ? argv[url_arg] : "udpm://239.255.76.67:7667?ttl=0", 4 << 20);
  lcm::LCM lcm(url);
  if (!lcm.good()) return 3;
  ffrig::rig::install_shutdown_handlers();
  if (mode == "echo") {
    Echo echo{&lcm, {}, {}, {}};
    lcm.subscribe("PING_U", &Echo::on, &echo)->setQueueCapacity(100000);
    while (!ffrig::rig::shutdown_requested()) ffrig::rig::handle_within(lcm, 100'000'000);
    return 0;
  }
  const long count = std::atol(argv[2]);
  const long period_ns = std::atol(argv[3]) * 1000;
  Ping ping;
  lcm.subscribe("PING_Y", &Ping::on, &ping)->setQueueCapacity(100000);
  ffrig_lcm::plant_input_t in{};
  unsigned char buf[128];
  // Wait for the echo to answer.
  for (int i = 0; i < 100 && !ping.got; ++i) {
    ping.expect = -1 - i;
    in.k = ping.expect;
    lcm.publish("PING_U", buf, static_cast<unsigned>(in.encode(buf, 0, sizeof buf)));
    ffrig::rig::handle_within(lcm, 100'000'000);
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
    lcm.publish("PING_U", buf, static_cast<unsigned>(in.encode(buf, 0, sizeof buf)));
    while (!ping.got && monotonic_ns() - sent < 200'000'000)
      ffrig::rig::handle_within(lcm, 200'000'000 - (monotonic_ns() - sent));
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
