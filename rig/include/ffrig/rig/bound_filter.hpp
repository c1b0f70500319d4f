// A kernel filter on LCM's receive socket that drops every datagram claiming more than its
// channel may carry, before LCM sees it.
//
// Why in the kernel: LCM 1.3.1 (lcm_udpm.c, _recv_message_fragment) mallocs a fragmented
// message's full declared size (up to 256 MB) when fragment 0 of a subscribed channel arrives,
// and hands the reassembled bytes to the handler: two forged datagrams cost a receiver 256 MB
// before ffrig could look at them. The filter is a classic BPF program (SO_ATTACH_FILTER, allowed
// unprivileged on one's own socket) that reads the LCM header of each datagram:
//   LC02 (one datagram): magic, seqno, channel NUL, payload: dropped if its channel is one of the
//     port's and the payload is longer than that channel's bound;
//   LC03 (a fragment): magic, seqno, msg_size, fragment_offset, fragment_no (u16),
//     fragments_in_msg (u16), then in fragment 0 the channel NUL: fragment 0 is dropped if
//     msg_size exceeds its channel's bound (another name: the port's largest bound); any other
//     fragment if msg_size exceeds the port's largest bound (LCM never allocates for those: they
//     only fill a buffer fragment 0 made).
// Anything else is passed (LCM drops what it cannot read, counting nothing).
#pragma once

#include <linux/filter.h>

#include <cstdint>
#include <string>
#include <vector>

namespace ffrig::rig {

/// One channel of a port and the most payload bytes its messages may have.
struct DatagramBound {
  std::string channel;
  std::uint32_t max_bytes;
};

/// The filter program for a port carrying `channels`; names not among them get the largest
/// bound. At most ~30 instructions run per datagram of the port's own channels.
/// @throws std::invalid_argument if a name is empty, over LCM's 63 characters, or the program
/// would exceed BPF's limits.
std::vector<sock_filter> bound_filter_program(const std::vector<DatagramBound>& channels);

/// Attaches `program` to the socket `fd` (replacing any filter there). "" or why not.
std::string attach_bound_filter(int fd, const std::vector<sock_filter>& program);

/// This process's IPv4 UDP sockets bound to `port` (LCM's receive sockets on that port: its
/// instances do not say which descriptor they read from), by scanning /proc/self/fd.
std::vector<int> udp_sockets_on_port(int port);

}  // namespace ffrig::rig
