// ffrig-view's side of the bus: subscribes to the task, theta, refusal, heartbeat and servo
// channels, verifies every message with the rig's Verifier (key, session, sequence, each
// channel's bound), decodes it with its payload size and hands it to the ViewModel. It publishes
// nothing: no Signer is ever made here.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>

#include "ffrig/rig/auth.hpp"
#include "ffrig/rig/message_bounds.hpp"
#include "view_model.hpp"

namespace ffrig::view {

class ViewListener {
 public:
  /// Subscribes on `control` (and the servo blocks on `servo`, their own port; nullptr: on
  /// `control`) with queues of `queue_capacity` messages. `model` outlives this object.
  ViewListener(lcm::LCM& control, lcm::LCM* servo, ViewModel& model, const rig::AuthSettings& auth,
               const rig::MessageBounds& bounds, std::int64_t queue_capacity);
  ViewListener(const ViewListener&) = delete;
  ViewListener& operator=(const ViewListener&) = delete;

  /// One message as the bus handed it: verified, then delivered.
  void on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept;
  /// One verified payload (the LCM encoding): decoded and handed to the model. A session log's
  /// events come here after their own check (rig::LogVerifier, session_files.hpp).
  void deliver(const void* data, std::size_t size, const std::string& channel) noexcept;
  /// The heartbeats' clock [ns]: from now on `ns` (a log's timeline); -1: CLOCK_MONOTONIC.
  void set_clock(std::int64_t ns) { clock_ns_ = ns; }
  std::int64_t refused() const { return verifier_.refused(); }
  std::int64_t undecodable() const { return undecodable_; }

 private:
  void dispatch(const lcm::ReceiveBuffer& payload, const std::string& channel);
  void bad(const std::string& channel);
  ViewModel& model_;
  rig::Verifier verifier_;
  std::int64_t undecodable_ = 0;
  std::int64_t clock_ns_ = -1;
};

}  // namespace ffrig::view
