#include "ffrig/rig/bus_url.hpp"

#include <fmt/format.h>

#include <cstdlib>

#include "ffrig/rig/bus_error.hpp"
#include "ffrig/rig/channels.hpp"

namespace ffrig::rig {

std::string provider_url(const std::string& url, std::int64_t recv_buf_size) {
  if (url.rfind("udpm://", 0) != 0 || recv_buf_size <= 0) return url;
  if (url.find("recv_buf_size=") != std::string::npos) return url;
  const char sep = url.find('?') == std::string::npos ? '?' : '&';
  return fmt::format("{}{}recv_buf_size={}", url, sep, recv_buf_size);
}

std::string bus_url(const LcmSettings& lcm, const std::string& cli_url) {
  return provider_url(cli_url.empty() ? lcm.url : cli_url, lcm.recv_buf_size);
}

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

namespace {

constexpr int largest_port_offset() {
  int m = 0;
  for (const ChannelInfo& c : kChannels) m = c.port_offset > m ? c.port_offset : m;
  return m;
}
static_assert(kAxisPortStride > largest_port_offset(), "an axis's ports overlap the next axis's");

// udpm://GROUP:PORT?OPTIONS at `port + offset` (LCM's own defaults when GROUP or PORT is missing);
// `what` names the reason in the error.
std::string udpm_at_offset(const std::string& url, long offset, const std::string& what) {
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
    throw BusError(fmt::format("the LCM URL '{}': {} needs port {} + {}, above 65535", url, what,
                               port, offset));
  return fmt::format("udpm://{}:{}{}", group, port + offset, rest);
}

}  // namespace

std::string channel_url(const std::string& url, const char* channel) {
  const int offset = channel_port_offset(channel);
  if (offset == 0 || url.rfind("udpm://", 0) != 0) return url;
  return udpm_at_offset(url, offset, channel);
}

std::string axis_bus_url(const std::string& url, std::size_t axis) {
  if (axis == 0 || url.rfind("udpm://", 0) != 0) return url;
  return udpm_at_offset(url, static_cast<long>(axis) * kAxisPortStride,
                        fmt::format("axis {}", axis));
}

}  // namespace ffrig::rig
