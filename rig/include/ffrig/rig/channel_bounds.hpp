// The most bytes a message on each of the rig's channels can have: its type's largest encoding
// under the configured bounds ([lcm] max_*, message_bounds.hpp) plus the authentication trailer.
// A receiver never needs to take more, so it takes no more: the kernel drops a datagram that
// claims more (bound_filter.hpp) and the Verifier refuses a message over its channel's bound
// before it hashes it (auth.hpp). Both come from this one table.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/message_bounds.hpp"

namespace ffrig::rig {

/// LCM 1.3.1 refuses a message declaring more than this (LCM_MAX_MESSAGE_SIZE, 256 MB): no
/// bound is larger.
inline constexpr std::size_t kLcmMaxMessageBytes = std::size_t{1} << 28;

struct ChannelBound {
  const char* channel;    ///< kChannels' name
  std::size_t max_bytes;  ///< [bytes] the largest message on the bus: encoding + trailer
  int port_offset;        ///< kChannels' port_offset
};
using ChannelBounds = std::array<ChannelBound, kChannels.size()>;

/// Every channel's bound under `bounds`, in kChannels' order. Allocates nothing.
ChannelBounds channel_bounds(const MessageBounds& bounds);
/// The bound of the channel named `channel`, or, for a name not in the table, the largest bound
/// of any channel (a name the rig does not use has no type to size it by).
std::size_t channel_max_bytes(const ChannelBounds& table, const char* channel);

}  // namespace ffrig::rig
