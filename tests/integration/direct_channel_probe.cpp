// The per-sample channel read straight from its socket (rig/direct_channel.hpp) on a real udpm
// bus: a RigBus receives FFRIG_PLANT_U through direct() while LCM publishes on that port, and a
// raw socket sends what LCM never would. In order, each sent once:
//   1. a u(k) by LCM (the genuine sender's path)                  -> handled
//   2. LCM_SELF_TEST by LCM on the same port (another channel)    -> dropped
//   3. an LC03 fragment naming FFRIG_PLANT_U                      -> dropped
//   4. an LC02 datagram whose channel has no NUL                  -> dropped
//   5. an LC02 FFRIG_PLANT_U with a payload over the bound        -> dropped (the kernel filter
//                                                                    or the length check)
//   6. a u(k) by LCM                                               -> handled
// Loopback keeps the order of one sender's datagrams, so when 6 is handled everything before it
// was read: no wait for a moment. Prints one JSON line: the handled messages' k and the count
// dropped; the test (test_direct_channel.py) checks them.
//   direct_channel_probe URL
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <ffrig_lcm/plant_input_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"

namespace {

using ffrig::rig::channel::kPlantInput;

struct Sink {
  std::vector<long> ks;
  void on_input(const lcm_recv_buf_t* rb, const char*) noexcept {
    ffrig_lcm::plant_input_t m{};
    if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) > 0) ks.push_back(m.k);
  }
};

void be32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: direct_channel_probe URL\n");
    return 2;
  }
  const std::string url = argv[1];
  lcm::LCM control(url);
  ffrig::rig::RigBus bus(control, url, {}, "direct_channel_probe");
  Sink sink;
  ffrig::rig::DirectChannel& u = bus.direct(kPlantInput);
  u.subscribe<Sink, &Sink::on_input>(&sink, 100);
  if (!u.direct()) {
    std::fprintf(stderr, "direct_channel_probe: %s has no socket of its own\n", url.c_str());
    return 1;
  }
  lcm::LCM& sender = bus.sender(kPlantInput);
  auto send_u = [&](long k) {
    ffrig_lcm::plant_input_t m{};
    m.task = 0;
    m.k = k;
    sender.publish(kPlantInput, &m);
  };
  // The raw datagrams go to the group and port FFRIG_PLANT_U travels on.
  const std::string u_url = ffrig::rig::channel_url(url, kPlantInput);
  const std::string group = u_url.substr(7, u_url.find(':', 7) - 7);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(ffrig::rig::udpm_port(u_url)));
  inet_pton(AF_INET, group.c_str(), &to.sin_addr);
  const int raw = socket(AF_INET, SOCK_DGRAM, 0);
  auto send_raw = [&](const std::vector<std::uint8_t>& d) {
    sendto(raw, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  };
  const std::string name = kPlantInput;

  send_u(1);
  const char text[] = "lcm self test";
  sender.publish("LCM_SELF_TEST", text, sizeof text - 1);
  std::vector<std::uint8_t> fragment;  // LC03: magic, seqno, size, offset, no, count, channel
  be32(fragment, 0x4c433033);
  be32(fragment, 7);
  be32(fragment, 64);
  be32(fragment, 0);
  be32(fragment, 2);  // fragment 0 of 2
  fragment.insert(fragment.end(), name.begin(), name.end());
  fragment.push_back(0);
  fragment.resize(fragment.size() + 32, 0);
  send_raw(fragment);
  std::vector<std::uint8_t> no_nul;  // LC02 whose channel runs past LCM's 63 characters
  be32(no_nul, 0x4c433032);
  be32(no_nul, 8);
  no_nul.resize(no_nul.size() + 100, 'A');
  send_raw(no_nul);
  std::vector<std::uint8_t> long_u;  // LC02 FFRIG_PLANT_U with 60000 bytes of payload
  be32(long_u, 0x4c433032);
  be32(long_u, 9);
  long_u.insert(long_u.end(), name.begin(), name.end());
  long_u.push_back(0);
  long_u.resize(long_u.size() + 60000, 0);
  send_raw(long_u);
  send_u(6);

  const std::int64_t end = ffrig::rig::monotonic_ns() + 5'000'000'000;
  while (sink.ks.size() < 2 && ffrig::rig::monotonic_ns() < end)
    if (bus.handle_within(100'000'000) < 0) return 1;
  close(raw);
  std::printf("{\"handled_k\": [");
  for (std::size_t i = 0; i < sink.ks.size(); ++i) std::printf("%s%ld", i ? ", " : "", sink.ks[i]);
  std::printf("], \"dropped\": %ld}\n", static_cast<long>(u.dropped()));
  return 0;
}
