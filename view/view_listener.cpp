// ffrig-view's side of the bus (view_listener.hpp).
#include "view_listener.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/servo_block_t.hpp>

#include <cstdio>
#include <optional>

#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"

namespace ffrig::view {
namespace {

/// A payload decoded as T; nullopt if it does not decode.
template <class T>
std::optional<T> decode(const lcm::ReceiveBuffer& rb) {
  T m;
  if (m.decode(rb.data, 0, static_cast<int>(rb.data_size)) < 0) return std::nullopt;
  return m;
}

}  // namespace

ViewListener::ViewListener(lcm::LCM& control, lcm::LCM* servo, ViewModel& model,
                           const rig::AuthSettings& auth, const rig::MessageBounds& bounds,
                           std::int64_t queue_capacity)
    : model_(model), verifier_(auth, "ffrig-view", nullptr, bounds) {
  namespace ch = rig::channel;
  // No plant traffic (u and y, 2 of every 3 messages at 2 kHz): the page does not show it.
  control
      .subscribe(
          "FFRIG_(SERVO|SERVO_BLK|TASK_START|TASK_END|THETA|THETA_DECISION|TUNER_REFUSAL|"
          "HEARTBEAT_.*)",
          &ViewListener::on_message, this)
      ->setQueueCapacity(static_cast<int>(queue_capacity));
  if (servo && servo != &control)
    servo->subscribe(ch::kServoBlock, &ViewListener::on_message, this)
        ->setQueueCapacity(static_cast<int>(queue_capacity));
}

void ViewListener::on_message(const lcm::ReceiveBuffer* rb, const std::string& channel) noexcept {
  const std::int64_t refused_before = verifier_.refused();
  const long n = verifier_.accept(rb, channel);
  if (n < 0) {
    if (verifier_.refused() > refused_before)
      model_.on_bus_problem(fmt::format("refused {}", verifier_.last_refusal()),
                            verifier_.refused());
    return;
  }
  deliver(rb->data, static_cast<std::size_t>(n), channel);
}

void ViewListener::deliver(const void* data, std::size_t size,
                           const std::string& channel) noexcept {
  try {
    lcm::ReceiveBuffer payload{};
    payload.data = const_cast<void*>(data);  // LCM's type; decode only reads
    payload.data_size = static_cast<std::uint32_t>(size);
    dispatch(payload, channel);
  } catch (const std::exception& e) {
    fmt::print(stderr, "ffrig-view: message on {}: {}\n", channel, e.what());
  }
}

void ViewListener::dispatch(const lcm::ReceiveBuffer& rb, const std::string& channel) {
  namespace ch = rig::channel;
  if (channel == ch::kServoBlock) {
    const auto b = decode<ffrig_lcm::servo_block_t>(rb);  // fixed size: nothing allocated
    if (!b || b->n < 1 || b->n > ffrig_lcm::servo_block_t::CAPACITY) return bad(channel);
    for (std::int32_t i = 0; i < b->n; ++i) model_.on_servo(b->samples[i]);
  } else if (channel == ch::kServo) {  // a replayed file of single samples
    const auto s = decode<ffrig_lcm::servo_sample_t>(rb);
    if (!s) return bad(channel);
    model_.on_servo(*s);
  } else if (channel == ch::kTaskStart) {
    const auto m = decode<ffrig_lcm::task_start_t>(rb);
    if (!m) return bad(channel);
    model_.on_task_start(*m);
  } else if (channel == ch::kTaskEnd) {
    const auto m = decode<ffrig_lcm::task_end_t>(rb);
    if (!m) return bad(channel);
    model_.on_task_end(*m);
  } else if (channel == ch::kTheta) {
    const auto m = decode<ffrig_lcm::theta_update_t>(rb);
    if (!m) return bad(channel);
    model_.on_update(*m);
  } else if (channel == ch::kThetaDecision) {
    const auto m = decode<ffrig_lcm::theta_decision_t>(rb);
    if (!m) return bad(channel);
    model_.on_decision(*m);
  } else if (channel == ch::kTunerRefusal) {
    const auto m = decode<ffrig_lcm::tuner_refusal_t>(rb);
    if (!m) return bad(channel);
    model_.on_refusal(*m);
  } else if (channel.rfind(ch::kHeartbeatPrefix, 0) == 0) {
    const auto m = decode<ffrig_lcm::heartbeat_t>(rb);
    if (!m) return bad(channel);
    model_.on_heartbeat(*m, clock_ns_ >= 0 ? clock_ns_ : rig::monotonic_ns());
  }
}

void ViewListener::bad(const std::string& channel) {
  ++undecodable_;
  const std::string what = fmt::format("a message on {} does not decode as its type", channel);
  fmt::print(stderr, "ffrig-view: {}\n", what);
  model_.on_bus_problem(what, verifier_.refused());
}

}  // namespace ffrig::view
