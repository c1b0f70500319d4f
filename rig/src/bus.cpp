#include "ffrig/rig/bus.hpp"

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "ffrig/rig/bound_filter.hpp"
#include "ffrig/rig/bus_error.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {

std::unique_ptr<lcm::LCM> open_bus(const std::string& url) {
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good())
    throw BusError(fmt::format(
        "cannot open the LCM bus '{}' (is the URL right, is there a multicast route, e.g. "
        "`ip route add 224.0.0.0/4 dev lo` for a host-only bus?)",
        url));
  return lcm;
}

RigBus::RigBus(lcm::LCM& control, std::string url, const MessageBounds& bounds, const char* process)
    : control_(control), url_(std::move(url)), bounds_(channel_bounds(bounds)), process_(process) {
  received_[0] = &control_;
  bound(control_, 0);
}

void RigBus::bound(lcm::LCM& lcm, int offset) {
  if (url_.rfind("udpm://", 0) != 0 || bounded_[static_cast<std::size_t>(offset)]) return;
  bounded_[static_cast<std::size_t>(offset)] = true;
  // LCM 1.3.1 opens the instance's receive socket (and starts its receive thread) when its file
  // descriptor is first asked for; until something subscribes it drops every message unread.
  lcm.getFileno();
  const long port = udpm_port(url_) + offset;
  std::vector<DatagramBound> channels;
  for (const ChannelBound& b : bounds_)
    if (b.port_offset == offset)
      channels.push_back({b.channel, static_cast<std::uint32_t>(b.max_bytes)});
  std::string why;
  const std::vector<int> fds = udp_sockets_on_port(static_cast<int>(port));
  if (fds.empty()) why = "no UDP socket of this process is bound to it";
  const std::vector<sock_filter> program = bound_filter_program(channels);
  for (int fd : fds) {
    why = attach_bound_filter(fd, program);
    if (!why.empty()) break;
  }
  if (!why.empty())
    fmt::print(stderr,
               "{}: cannot bound the messages of port {} ({}): a forged message there can make "
               "this process allocate up to {} MB\n",
               process_, port, why, kLcmMaxMessageBytes >> 20);
}

RigBus::~RigBus() = default;

lcm::LCM* RigBus::own(const char* channel) {
  const std::string url = channel_url(url_, channel);
  if (url == url_) return nullptr;
  const auto offset = static_cast<std::size_t>(channel_port_offset(channel));
  if (offset >= kMaxInstances)
    throw BusError(fmt::format("{}: port offset {} out of range", channel, offset));
  if (!own_[offset]) own_[offset] = open_bus(url);
  return own_[offset].get();
}

lcm::LCM& RigBus::of(const char* channel) {
  lcm::LCM* lcm = own(channel);
  if (!lcm) return control_;
  bound(*lcm, channel_port_offset(channel));
  if (std::find(received_.begin(), received_.begin() + n_received_, lcm) ==
      received_.begin() + n_received_)
    received_[n_received_++] = lcm;
  return *lcm;
}

std::unique_ptr<DirectChannel> RigBus::open_direct(const char* channel,
                                                   const std::string& bus_url) const {
  const auto offset = static_cast<std::size_t>(channel_port_offset(channel));
  if (offset == 0 || offset >= kMaxInstances)
    throw BusError(fmt::format("{}: not a per-sample channel of a port of its own", channel));
  std::size_t max_bytes = 0;
  for (const ChannelBound& b : bounds_)
    if (std::strcmp(b.channel, channel) == 0) max_bytes = b.max_bytes;
  return std::make_unique<DirectChannel>(channel_url(bus_url, channel), channel,
                                         static_cast<std::uint32_t>(max_bytes), control_, process_);
}

DirectChannel& RigBus::direct(const char* channel) {
  const auto offset = static_cast<std::size_t>(channel_port_offset(channel));
  if (offset >= kMaxInstances || !direct_[offset]) {
    std::unique_ptr<DirectChannel> opened = open_direct(channel, url_);
    direct_[offset] = std::move(opened);
    if (direct_[offset]->direct()) direct_received_[n_direct_++] = direct_[offset].get();
  }
  return *direct_[offset];
}

DirectChannel& RigBus::direct(const char* channel, const std::string& bus_url) {
  if (bus_url.empty() || bus_url == url_) return direct(channel);
  if (elsewhere_) {
    if (std::strcmp(elsewhere_->channel(), channel) == 0) return *elsewhere_;
    throw BusError(fmt::format("{}: a second channel of another bus", channel));
  }
  elsewhere_ = open_direct(channel, bus_url);
  if (elsewhere_->direct()) direct_received_[n_direct_++] = elsewhere_.get();
  return *elsewhere_;
}

lcm::LCM& RigBus::sender(const char* channel) {
  lcm::LCM* lcm = own(channel);
  return lcm ? *lcm : control_;
}

int RigBus::handle_within(std::int64_t timeout_ns) {
  if (n_received_ == 1 && n_direct_ == 0) return rig::handle_within(control_, timeout_ns);
  std::array<pollfd, 2 * kMaxInstances + 1> pfd{};
  for (std::size_t i = 0; i < n_received_; ++i) pfd[i] = {received_[i]->getFileno(), POLLIN, 0};
  for (std::size_t i = 0; i < n_direct_; ++i)
    pfd[n_received_ + i] = {direct_received_[i]->fd(), POLLIN, 0};
  if (timeout_ns < 0) timeout_ns = 0;
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000),
              static_cast<long>(timeout_ns % 1000000000)};
  const int rc = ppoll(pfd.data(), n_received_ + n_direct_, &ts, nullptr);
  if (rc < 0) return errno == EINTR ? 0 : -1;
  // The per-sample channels first (read here or by their instances); the control bus only when
  // none of them has a message: a task end is published after the task's last servo sample and
  // is best handled after it.
  int handled = 0;
  for (std::size_t i = 0; i < n_direct_ && rc > 0; ++i) {
    if ((pfd[n_received_ + i].revents & POLLIN) == 0) continue;
    const int got = direct_received_[i]->handle_ready();
    if (got < 0) return -1;
    handled += got;
  }
  for (std::size_t i = 1; i < n_received_ && rc > 0; ++i) {
    if ((pfd[i].revents & POLLIN) == 0) continue;
    if (received_[i]->handle() != 0) return -1;
    ++handled;
  }
  if (handled == 0 && rc > 0 && (pfd[0].revents & POLLIN) != 0) {
    if (control_.handle() != 0) return -1;
    ++handled;
  }
  return handled;
}

void RigBus::warm_up(std::int64_t wait_ns) {
  static const char kText[] = "lcm self test";
  for (const auto& lcm : own_)  // every instance publishes: its first publish allocates
    if (lcm) lcm->publish("LCM_SELF_TEST", kText, static_cast<unsigned>(sizeof kText - 1));
  const std::int64_t end = monotonic_ns() + wait_ns;
  for (std::int64_t now = monotonic_ns(); now < end; now = monotonic_ns())
    if (handle_within(end - now) < 0) return;
}

int RigBus::handle_ready() {
  int n = 0;
  for (int got; (got = handle_within(0)) > 0;) n += got;
  return n;
}

int handle_within(lcm::LCM& lcm, std::int64_t timeout_ns) {
  pollfd pfd{lcm.getFileno(), POLLIN, 0};
  if (timeout_ns < 0) timeout_ns = 0;
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000),
              static_cast<long>(timeout_ns % 1000000000)};
  const int rc = ppoll(&pfd, 1, &ts, nullptr);
  if (rc < 0) return errno == EINTR ? 0 : -1;
  if (rc == 0) return 0;
  return lcm.handle() == 0 ? 1 : -1;
}

int handle_ready(lcm::LCM& lcm) {
  int n = 0;
  while (handle_within(lcm, 0) == 1) ++n;
  return n;
}

bool serve_until_shutdown(lcm::LCM& lcm, const char* process, const std::string& bus) {
  while (!shutdown_requested()) {
    if (handle_within(lcm, 100'000'000) < 0) {
      fmt::print(stderr, "{}: LCM handle failed on {}\n", process, bus);
      return false;
    }
  }
  return true;
}

bool serve_until_shutdown(RigBus& rig_bus, const char* process, const std::string& bus) {
  while (!shutdown_requested()) {
    if (rig_bus.handle_within(100'000'000) < 0) {
      fmt::print(stderr, "{}: LCM handle failed on {}\n", process, bus);
      return false;
    }
  }
  return true;
}

}  // namespace ffrig::rig
