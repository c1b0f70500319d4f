#include "ffrig/rig/direct_channel.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <regex>

#include "ffrig/rig/bound_filter.hpp"
#include "ffrig/rig/bus_error.hpp"
#include "ffrig/rig/bus_url.hpp"
#include "ffrig/rig/clocks.hpp"

namespace ffrig::rig {
namespace {

constexpr std::uint32_t kShortMagic = 0x4c433032;  // "LC02": a message in one datagram
constexpr std::size_t kHeaderBytes = 8;            // magic, sequence number
constexpr std::size_t kMaxChannelBytes = 63;       // LCM's longest channel name

// The group of a udpm://GROUP:PORT?OPTIONS URL and its recv_buf_size option (0: none).
void parse_udpm(const std::string& url, std::string& group, long& recv_buf_size) {
  static const std::regex form(R"(^udpm://([0-9.]+)(:[0-9]+)?(\?.*)?$)");
  std::smatch m;
  if (!std::regex_match(url, m, form)) throw BusError("cannot read the udpm URL '" + url + "'");
  group = m[1];
  recv_buf_size = 0;
  static const std::regex option(R"([?&]recv_buf_size=([0-9]+))");
  const std::string options = m[3];
  if (std::regex_search(options, m, option)) recv_buf_size = std::stol(m[1]);
}

}  // namespace

DirectChannel::DirectChannel(const std::string& url, const char* channel, std::uint32_t max_bytes,
                             lcm::LCM& fallback, const char* process)
    : channel_(channel), fallback_(fallback) {
  if (url.rfind("udpm://", 0) != 0) return;
  std::string group;
  long recv_buf_size = 0;
  parse_udpm(url, group, recv_buf_size);
  const long port = udpm_port(url);
  // As LCM 1.3.1's udpm provider opens its receive socket (lcm_udpm.c): every socket of the
  // group on the port gets each datagram.
  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0)
    throw BusError(fmt::format("{}: cannot open a UDP socket: {}", url, strerror(errno)));
  const int one = 1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  ip_mreq mreq{};
  const bool ok = setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) == 0 &&
                  (recv_buf_size <= 0 ||
                   setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &recv_buf_size, sizeof(int)) == 0) &&
                  bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) == 0 &&
                  inet_pton(AF_INET, group.c_str(), &mreq.imr_multiaddr) == 1 &&
                  setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) == 0;
  if (!ok) {
    const std::string why = strerror(errno);
    close(fd_);
    fd_ = -1;
    throw BusError(fmt::format("{}: cannot receive {} there: {}", url, channel, why));
  }
  const std::string why = attach_bound_filter(fd_, bound_filter_program({{channel_, max_bytes}}));
  if (!why.empty())
    fmt::print(stderr, "{}: cannot bound the messages of port {} ({})\n", process, port, why);
  buffer_.resize(kHeaderBytes + kMaxChannelBytes + 1 + max_bytes + 1);
}

DirectChannel::~DirectChannel() {
  if (fd_ >= 0) close(fd_);
}

void DirectChannel::subscribe(Handler handler, void* user, int capacity) {
  handler_ = handler;
  user_ = user;
  if (direct()) return;
  lcm_subscription_t* s =
      lcm_subscribe(fallback_.getUnderlyingLCM(), channel_.c_str(), handler, user);
  if (!s) throw BusError("cannot subscribe to " + channel_);
  lcm_subscription_set_queue_capacity(s, capacity);
}

int DirectChannel::fd() const { return direct() ? fd_ : fallback_.getFileno(); }

int DirectChannel::handle_ready() {
  if (!direct()) return fallback_.handle() == 0 ? 1 : -1;
  // One message per call: reading on to the empty socket would cost every sample a recv that
  // fails with EAGAIN (the 6-axis plant 4-5 of them a tick). The socket stays readable while
  // more are queued, so the caller's next poll returns at once for them.
  for (;;) {
    const ssize_t n = recv(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
      if (errno == EINTR) continue;
      return -1;
    }
    const auto size = static_cast<std::size_t>(n);
    std::uint32_t magic = 0;
    if (size > buffer_.size() || size < kHeaderBytes + 2) {
      ++dropped_;  // longer than the channel's bound allows (cut short), or no message
      continue;
    }
    std::memcpy(&magic, buffer_.data(), sizeof magic);
    const char* name = reinterpret_cast<const char*>(buffer_.data() + kHeaderBytes);
    const std::size_t room = std::min(size - kHeaderBytes, kMaxChannelBytes + 1);
    const void* nul = std::memchr(name, 0, room);
    if (ntohl(magic) != kShortMagic || nul == nullptr || std::strcmp(name, channel_.c_str()) != 0) {
      ++dropped_;  // a fragment, another channel (LCM_SELF_TEST), or not LCM's
      continue;
    }
    const std::size_t offset =
        static_cast<std::size_t>(static_cast<const char*>(nul) - name) + kHeaderBytes + 1;
    lcm_recv_buf_t rb{buffer_.data() + offset, static_cast<std::uint32_t>(size - offset),
                      utime_now(), nullptr};
    if (handler_) handler_(&rb, channel_.c_str(), user_);
    return 1;
  }
}

}  // namespace ffrig::rig
