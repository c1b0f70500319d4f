// A per-sample channel (u or y, a port of its own: bus.hpp) received straight from its UDP
// socket by the loop's own thread, without LCM 1.3's receive thread.
//
// Why: LCM 1.3.1's udpm provider reads every datagram on a thread of its own, queues it and wakes
// the application through a pipe: per message two threads woken and a pipe written and read. On
// a 2-core machine at 2 kHz that is most of what a 6-axis rig costs (measured: the seven LCM
// receive threads of a 6-axis session took about a third of the rig's CPU per tick, and each
// context switch is dear under virtualisation). u(k) and y(k) are one short datagram each (LCM's
// LC02 layout: magic, sequence number, channel NUL, payload), so the loop reads it itself: one
// wake-up per message. The sender stays LCM's, so the wire format, lcm-spy, the logger and the
// bound filter (bound_filter.hpp, attached to this socket too) are unchanged.
//
// Another provider (memq://, in the unit tests) has no socket: the channel is then received
// through the LCM instance given, with LCM's own dispatch.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ffrig::rig {

class DirectChannel {
 public:
  using Handler = void (*)(const lcm_recv_buf_t*, const char*, void*);

  /// On udpm: a socket of its own on `url` (the channel's port), joined to its group, with the
  /// URL's recv_buf_size and the bound filter of `max_bytes`; elsewhere: through `fallback`.
  /// @throws BusError if the socket cannot be opened.
  DirectChannel(const std::string& url, const char* channel, std::uint32_t max_bytes,
                lcm::LCM& fallback, const char* process);
  ~DirectChannel();
  DirectChannel(const DirectChannel&) = delete;
  DirectChannel& operator=(const DirectChannel&) = delete;

  /// Each message of the channel goes to owner->*Method (one subscriber; LCM's queue of
  /// `capacity` on the fallback).
  template <class Owner, void (Owner::*Method)(const lcm_recv_buf_t*, const char*) noexcept>
  void subscribe(Owner* owner, int capacity) {
    subscribe([](const lcm_recv_buf_t* rb, const char* ch,
                 void* user) { (static_cast<Owner*>(user)->*Method)(rb, ch); },
              owner, capacity);
  }
  void subscribe(Handler handler, void* user, int capacity);

  const char* channel() const { return channel_.c_str(); }
  /// True: its own socket (udpm); false: LCM's instance (its fd is that instance's).
  bool direct() const { return fd_ >= 0; }
  /// The descriptor to wait on.
  int fd() const;
  /// Dispatches the next message of the channel (direct: datagrams that are none are read and
  /// dropped on the way; 0 if the socket has none left) or one LCM message (fallback, after
  /// fd() was readable). Returns how many (0 or 1), -1 if the socket or LCM failed. One a call:
  /// the socket stays readable while more are queued. Allocates nothing.
  int handle_ready();
  /// Datagrams read that were not a whole message of this channel (another channel on the
  /// port, a fragment, cut short): dropped, as LCM drops what no one subscribes to.
  std::int64_t dropped() const { return dropped_; }

 private:
  std::string channel_;
  lcm::LCM& fallback_;
  int fd_ = -1;
  Handler handler_ = nullptr;
  void* user_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  std::int64_t dropped_ = 0;
};

}  // namespace ffrig::rig
