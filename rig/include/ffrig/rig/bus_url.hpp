// The LCM provider URLs of the rig: the one a process opens and the one each channel travels on.
#pragma once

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

}  // namespace ffrig::rig
