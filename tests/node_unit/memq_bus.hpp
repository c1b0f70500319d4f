// The node unit tests' bus: LCM's memq:// provider (one process, no network, no root). A
// message published on a memq instance is queued and delivered to that instance's subscribers
// on a later handle(), one per call, in order: a node and the test's stand-ins for the other
// processes share one instance and take turns on one thread, deterministically.
#pragma once

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <deque>
#include <functional>
#include <string>
#include <vector>

#include "../rig_unit/test_auth.hpp"
#include "ffrig/rig/auth.hpp"

namespace ffrig::rig::test {

/// A stand-in process on the memq bus: signs what it publishes, verifies what it receives
/// (with its own Verifier, as a real process does) and hands on the decoded message.
class StandIn {
 public:
  StandIn(lcm::LCM& lcm, const AuthSettings& auth, const char* name)
      : lcm_(lcm), signer_(auth), verifier_(auth, name, nullptr) {}

  template <class Message>
  void publish(const char* channel, const Message& m) {
    ASSERT_GE(signer_.publish(lcm_, channel, m), 0) << channel;
  }

  /// Signs and publishes raw bytes (an LCM encoding, hostile or not).
  void publish_bytes(const char* channel, std::vector<std::uint8_t> bytes) {
    const std::size_t n = bytes.size();
    bytes.resize(n + kTrailerBytes);
    ASSERT_GE(signer_.publish_encoded(lcm_, channel, bytes.data(), n, bytes.size()), 0) << channel;
  }

  /// Calls `f` with each authentic message on `channel` decoded as Message.
  template <class Message>
  void on(const std::string& channel, std::function<void(const Message&)> f) {
    handlers_.push_back([this, f](const lcm_recv_buf_t* rb, const char* ch) {
      const long n = verifier_.accept(rb, ch);
      if (n < 0) return;
      Message m;
      if (m.decode(rb->data, 0, static_cast<int>(n)) < 0) {
        ADD_FAILURE() << "a message on " << ch << " does not decode";
        return;
      }
      f(m);
    });
    struct Trampoline {
      static void call(const lcm_recv_buf_t* rb, const char* ch, void* user) {
        (*static_cast<Handler*>(user))(rb, ch);
      }
    };
    lcm_subscribe(lcm_.getUnderlyingLCM(), channel.c_str(), &Trampoline::call, &handlers_.back());
  }

  std::int64_t refused() const { return verifier_.refused(); }

 private:
  using Handler = std::function<void(const lcm_recv_buf_t*, const char*)>;
  lcm::LCM& lcm_;
  Signer signer_;
  Verifier verifier_;
  std::deque<Handler> handlers_;  // a deque: their addresses (the subscriptions' user data) stay
};

}  // namespace ffrig::rig::test
