// The LCM provider URLs of the rig: the one a process opens and the one each channel travels on.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "ffrig/rig/bus_error.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

/// `url` with recv_buf_size=<bytes> added if it is a udpm URL without one.
std::string provider_url(const std::string& url, std::int64_t recv_buf_size);
/// The bus a process opens: `cli_url` (--lcm-url) if given, else [lcm] url, with the receive
/// buffer of [lcm] recv_buf_size.
std::string bus_url(const LcmSettings& lcm, const std::string& cli_url);

/// The port of a udpm://GROUP:PORT?OPTIONS URL (LCM's own 7667 when it names none).
/// @throws BusError if the port cannot be read.
long udpm_port(const std::string& url);

/// The URL `channel` travels on, given the rig's URL: on udpm, a channel with a port of its own
/// (channels.hpp port_offset, the per-sample stream) goes to the same group, ttl and options at
/// port + offset; any other channel, and every channel of another provider (memq://, file://),
/// travels on `url` itself. @throws BusError for a udpm URL whose port cannot be read.
std::string channel_url(const std::string& url, const char* channel);

/// The ports one axis's bus takes: the URL's and one per per-sample channel (channels.hpp).
inline constexpr long kAxisPortStride = 4;
/// The bus of axis `axis` of a multi-axis stage (docs/_incoming/mimorig.md): each axis's
/// controller and logger talk on a bus of their own, the rig's channels unchanged; on udpm it
/// is the same group, ttl and options at port + 4 axis (axis 0 is `url` itself, so a one-axis
/// rig is today's). Other providers (memq://) have one bus: `url`.
/// @throws BusError for a udpm URL whose port cannot be read or a port above 65535.
std::string axis_bus_url(const std::string& url, std::size_t axis);

}  // namespace ffrig::rig
