#include "ffrig/rig/bus.hpp"

#include "ffrig/rig/bound_filter.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <fmt/format.h>
#include <poll.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include <csignal>
#include <ctime>
#include <fstream>

namespace ffrig::rig {

std::string provider_url(const std::string& url, std::int64_t recv_buf_size) {
  if (url.rfind("udpm://", 0) != 0 || recv_buf_size <= 0) return url;
  if (url.find("recv_buf_size=") != std::string::npos) return url;
  const char sep = url.find('?') == std::string::npos ? '?' : '&';
  return fmt::format("{}{}recv_buf_size={}", url, sep, recv_buf_size);
}

std::unique_ptr<lcm::LCM> open_bus(const std::string& url) {
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good())
    throw BusError(fmt::format(
        "cannot open the LCM bus '{}' (is the URL right, is there a multicast route, e.g. "
        "`ip route add 224.0.0.0/4 dev lo` for a host-only bus?)",
        url));
  return lcm;
}

namespace {
// The port of a udpm://GROUP:PORT?OPTIONS URL (LCM's own 7667 when it names none).
long udpm_port(const std::string& url) {
  const std::size_t host = 7;
  const std::size_t options = url.find('?', host);
  const std::string address =
      url.substr(host, options == std::string::npos ? std::string::npos : options - host);
  long port = 7667;
  if (const std::size_t colon = address.rfind(':'); colon != std::string::npos) {
    char* end = nullptr;
    const std::string digits = address.substr(colon + 1);
    port = std::strtol(digits.c_str(), &end, 10);
    if (digits.empty() || *end != '\0' || port <= 0 || port > 65535)
      throw BusError(fmt::format("cannot read the port of the LCM URL '{}'", url));
  }
  return port;
}
}  // namespace

std::string channel_url(const std::string& url, const char* channel) {
  const int offset = channel_port_offset(channel);
  if (offset == 0 || url.rfind("udpm://", 0) != 0) return url;
  // udpm://GROUP:PORT?OPTIONS (LCM's own defaults when GROUP or PORT is missing).
  const std::size_t host = 7;
  const std::size_t options = url.find('?', host);
  const std::string address =
      url.substr(host, options == std::string::npos ? std::string::npos : options - host);
  const std::string rest = options == std::string::npos ? "" : url.substr(options);
  const std::size_t colon = address.rfind(':');
  const std::string group = colon != std::string::npos ? address.substr(0, colon)
                            : address.empty()          ? "239.255.76.67"
                                                       : address;
  const long port = udpm_port(url);
  if (port + offset > 65535)
    throw BusError(fmt::format("the LCM URL '{}': {} needs port {} + {}, above 65535", url, channel,
                               port, offset));
  return fmt::format("udpm://{}:{}{}", group, port + offset, rest);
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

lcm::LCM& RigBus::sender(const char* channel) {
  lcm::LCM* lcm = own(channel);
  return lcm ? *lcm : control_;
}

int RigBus::handle_within(std::int64_t timeout_ns) {
  if (n_received_ == 1) return rig::handle_within(control_, timeout_ns);
  std::array<pollfd, kMaxInstances> pfd{};
  for (std::size_t i = 0; i < n_received_; ++i) pfd[i] = {received_[i]->getFileno(), POLLIN, 0};
  if (timeout_ns < 0) timeout_ns = 0;
  timespec ts{static_cast<time_t>(timeout_ns / 1000000000),
              static_cast<long>(timeout_ns % 1000000000)};
  const int rc = ppoll(pfd.data(), n_received_, &ts, nullptr);
  if (rc < 0) return errno == EINTR ? 0 : -1;
  // The per-sample instances first; the control bus only when none of them has a message: a
  // task end is published after the task's last servo sample and is best handled after it.
  int handled = 0;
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

std::int64_t utime_now() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

std::int64_t monotonic_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

namespace {
volatile std::sig_atomic_t g_shutdown = 0;
extern "C" void on_signal(int) { g_shutdown = 1; }
}  // namespace

std::string bus_url(const LcmSettings& lcm, const std::string& cli_url) {
  return provider_url(cli_url.empty() ? lcm.url : cli_url, lcm.recv_buf_size);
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

namespace {
// A FILE* over a file descriptor whose writes never fail: what cannot be written (a full disk,
// stderr on /dev/full, a closed pipe) is dropped. fmt::print throws on a failing stream, and a
// process must not die because its diagnostics cannot be written.
ssize_t write_dropping_errors(void* cookie, const char* buf, size_t size) {
  const int fd = static_cast<int>(reinterpret_cast<std::intptr_t>(cookie));
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, buf + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  return static_cast<ssize_t>(size);
}

FILE* never_failing(int fd, int buffering) {
  cookie_io_functions_t io{};
  io.write = write_dropping_errors;
  FILE* f = fopencookie(reinterpret_cast<void*>(static_cast<std::intptr_t>(fd)), "w", io);
  if (f) setvbuf(f, nullptr, buffering, BUFSIZ);
  return f;
}
}  // namespace

int guarded_main(const char* process, int (*body)(int, char**), int argc, char** argv) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (FILE* f = never_failing(STDOUT_FILENO, _IOLBF)) stdout = f;
  if (FILE* f = never_failing(STDERR_FILENO, _IOLBF)) stderr = f;
  try {
    return body(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", process, e.what());
    return 2;
  }
}

void raise_priority(int nice, const char* process) {
  if (nice == 0) return;
  if (setpriority(PRIO_PROCESS, 0, nice) != 0)
    fmt::print(stderr,
               "{}: cannot set nice {} ({}); under CPU load it may lose packets (counted and "
               "reported)\n",
               process, nice, std::strerror(errno));
}

void install_shutdown_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: blocking calls return EINTR and the loop sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool shutdown_requested() { return g_shutdown != 0; }
void request_shutdown() { g_shutdown = 1; }

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string hex64(std::uint64_t v) { return fmt::format("{:016x}", v); }

std::string file_fnv1a64(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t h = fnv1a64(nullptr, 0);
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    h = fnv1a64(buf, static_cast<std::size_t>(in.gcount()), h);
  }
  return hex64(h);
}

}  // namespace ffrig::rig
