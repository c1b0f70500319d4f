// The rig's bus: opening it, its instances per port (RigBus), allocation-free subscriptions and
// waiting on it with a sub-millisecond timeout. URLs: bus_url.hpp; clocks: clocks.hpp; shutdown:
// shutdown.hpp; FNV-1a: fnv1a.hpp; nice: priority.hpp; guarded_main: guarded_main.hpp.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "ffrig/rig/bus_error.hpp"
#include "ffrig/rig/channel_bounds.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/direct_channel.hpp"
#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

/// An open LCM instance. @throws BusError naming the URL if LCM cannot open it.
std::unique_ptr<lcm::LCM> open_bus(const std::string& url);

/// The LCM instances a process of the rig talks through: the control bus (the rig's URL) and,
/// on udpm, one instance per per-sample channel it uses, on that channel's port. A process
/// receives on the instances it asks for with of() and only publishes on those it asks for with
/// sender(): LCM 1.3 opens an instance's receiving socket (and its receive thread) as soon as its
/// file descriptor is asked for, and a socket on the port of one's own stream receives every
/// message one sends there (the plant its own y, the controller its own u and servo blocks).
/// On other providers every channel is on the control instance.
///
/// Every instance it receives on is bounded (udpm only): a kernel filter on its receive socket
/// drops each datagram that claims more than its channel's bound under `bounds`
/// (channel_bounds.hpp, bound_filter.hpp), so that no forged length makes LCM allocate more. The
/// filter is attached when the instance is first asked for, before anything subscribes on it (LCM
/// drops what no one subscribes to without allocating). If it cannot be attached, one line on
/// stderr says so (naming `process` and the port) and the process goes on unbounded.
class RigBus {
 public:
  /// `control` is open on `url` and outlives this object; it is bounded here.
  RigBus(lcm::LCM& control, std::string url, const MessageBounds& bounds = {},
         const char* process = "ffrig");
  RigBus(const RigBus&) = delete;
  RigBus& operator=(const RigBus&) = delete;
  ~RigBus();

  lcm::LCM& control() { return control_; }
  const std::string& url() const { return url_; }
  /// The instance `channel` is received on, opened on first use (before the loop: opening
  /// allocates) and waited on by handle_within. @throws BusError if it cannot be opened.
  lcm::LCM& of(const char* channel);
  /// `channel` (a per-sample one: u or y) received by the caller's thread straight from its
  /// socket (direct_channel.hpp: no LCM receive thread), opened on first use and waited on by
  /// handle_within; on other providers through the control bus. A process receives a channel
  /// either here or through of(), never both (it would get each message twice).
  /// @throws BusError if it cannot be opened.
  DirectChannel& direct(const char* channel);
  /// The same for a channel of another bus of the rig: `channel` at its port offset from
  /// `bus_url` (a multi-axis controller reads FFRIG_STAGE_Y on axis 0's bus), received and
  /// waited on like this bus's own. One such channel; the same URL as this bus's: direct(channel).
  /// @throws BusError if it cannot be opened, or a second one is asked for.
  DirectChannel& direct(const char* channel, const std::string& bus_url);
  /// The instance `channel` is published on, never waited on (no socket receives there unless
  /// of() asks for the same port). @throws BusError if it cannot be opened.
  lcm::LCM& sender(const char* channel);

  /// Waits until a message is ready on any instance received on or `timeout_ns` passed, then
  /// dispatches one message from each ready per-sample instance, or, if none is ready, one from
  /// the control bus. Returns how many were handled, 0 on timeout, -1 on error. Allocates
  /// nothing.
  int handle_within(std::int64_t timeout_ns);
  /// Dispatches every message that is ready now on any instance received on; returns how many.
  int handle_ready();
  /// Before a loop that must not allocate: LCM (GLib) allocates its locks on an instance's first
  /// publish and first dispatch. Publishes LCM's own self-test message (channel LCM_SELF_TEST,
  /// which every LCM instance sends when it starts receiving and no one subscribes to) on each
  /// instance of a port of its own and dispatches what comes back for up to `wait_ns`.
  void warm_up(std::int64_t wait_ns);

 private:
  static constexpr std::size_t kMaxInstances = 4;  // control + u, y, servo samples
  /// The instance of `channel`'s port, opened if needed; nullptr: the control bus.
  lcm::LCM* own(const char* channel);
  /// `channel` (a per-sample one) straight from its socket at its port offset from `bus_url`,
  /// bounded by this bus's bounds. @throws BusError for a channel without a port of its own.
  std::unique_ptr<DirectChannel> open_direct(const char* channel, const std::string& bus_url) const;
  /// Attaches the bound filter to the receive socket of `lcm`, the instance of port offset
  /// `offset` (once; udpm only).
  void bound(lcm::LCM& lcm, int offset);
  lcm::LCM& control_;
  std::string url_;
  ChannelBounds bounds_;
  const char* process_;
  std::array<bool, kMaxInstances> bounded_{};                 // by port offset
  std::array<std::unique_ptr<lcm::LCM>, kMaxInstances> own_;  // by port offset (0 unused)
  std::array<lcm::LCM*, kMaxInstances> received_{};           // distinct instances received on
  std::size_t n_received_ = 1;
  std::array<std::unique_ptr<DirectChannel>, kMaxInstances> direct_;  // by port offset
  std::unique_ptr<DirectChannel> elsewhere_;  // the one channel of another bus (direct(c, url))
  std::array<DirectChannel*, kMaxInstances + 1> direct_received_{};  // those with a socket
  std::size_t n_direct_ = 0;
};

/// Subscribes owner->*Method to `channel` (a regex) through LCM's C API, with a queue of
/// `capacity` messages. Unlike lcm::LCM::subscribe, whose wrapper builds a std::string of the
/// channel name for every message (an allocation for names over 15 characters), this passes
/// the name as it is: fit for the control loop.
template <class Owner, void (Owner::*Method)(const lcm_recv_buf_t*, const char*) noexcept>
lcm_subscription_t* subscribe_c(lcm::LCM& lcm, const std::string& channel, Owner* owner,
                                int capacity) {
  auto trampoline = [](const lcm_recv_buf_t* rb, const char* ch, void* user) {
    (static_cast<Owner*>(user)->*Method)(rb, ch);
  };
  lcm_subscription_t* s = lcm_subscribe(lcm.getUnderlyingLCM(), channel.c_str(), trampoline, owner);
  if (!s) throw BusError("cannot subscribe to " + channel);
  lcm_subscription_set_queue_capacity(s, capacity);
  return s;
}

/// Waits until a message is ready or `timeout_ns` passed, then dispatches at most one message.
/// Returns 1 if one was handled, 0 on timeout, -1 on error. Allocates nothing.
int handle_within(lcm::LCM& lcm, std::int64_t timeout_ns);
/// Handles messages until SIGINT/SIGTERM; false (after saying so) if LCM itself fails.
bool serve_until_shutdown(lcm::LCM& lcm, const char* process, const std::string& bus);
/// The same over every instance of `rig_bus`.
bool serve_until_shutdown(RigBus& rig_bus, const char* process, const std::string& bus);
/// Dispatches every message that is ready now (without waiting); returns how many.
int handle_ready(lcm::LCM& lcm);

}  // namespace ffrig::rig
