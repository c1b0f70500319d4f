#include "mid_task_inbox.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <string>
#include <type_traits>

#include "ffrig/rig/message_bounds.hpp"

namespace ffrig::rig {
namespace {

constexpr std::size_t kRawSlot = 1 << 16;  // bytes kept of a theta/refusal arriving mid-task

// Between tasks: decode now. During a task: keep the bytes (no allocation, capacity reserved).
template <class Message>
void take_control_message(const lcm_recv_buf_t* rb, bool in_task, std::vector<std::uint8_t>& raw,
                          bool& raw_pending, std::int64_t& dropped, std::vector<Message>& inbox,
                          Heartbeat& heartbeat, const char* channel, const MessageBounds& bounds) {
  heartbeat.count_received();
  if (in_task) {
    if (raw_pending || rb->data_size > raw.capacity()) {
      ++dropped;
      return;
    }
    raw.assign(static_cast<const std::uint8_t*>(rb->data),
               static_cast<const std::uint8_t*>(rb->data) + rb->data_size);
    raw_pending = true;
    return;
  }
  try {
    Message m;
    std::string why;
    if (!decode_bounded(m, rb->data, rb->data_size, bounds, channel, why)) {
      heartbeat.count_decode_error();
      fmt::print(stderr, "ffrig-controller: {}; ignored\n", why);
      return;
    }
    inbox.push_back(std::move(m));
  } catch (const std::exception& e) {
    heartbeat.count_decode_error();
    fmt::print(stderr, "ffrig-controller: a message on {} is corrupt ({}); ignored\n", channel,
               e.what());
  }
}

}  // namespace

MidTaskInbox::MidTaskInbox(ControllerPorts ports, const TaskLoop& loop)
    : ports_(ports), loop_(loop) {
  theta_raw_.reserve(kRawSlot);
  refusal_raw_.reserve(kRawSlot);
}

void MidTaskInbox::on_theta(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  lcm_recv_buf_t payload;
  if (!ports_.verifier.accept(rb, channel, payload)) return;
  if (loop_.in_task() && !theta_raw_pending_) arrived_during_task_ = loop_.task();
  take_control_message(&payload, loop_.in_task(), theta_raw_, theta_raw_pending_, raw_dropped_,
                       theta_inbox_, ports_.heartbeat, channel::kTheta,
                       ports_.config.process.lcm.bounds);
}

void MidTaskInbox::on_refusal(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  lcm_recv_buf_t payload;
  if (!ports_.verifier.accept(rb, channel, payload)) return;
  take_control_message(&payload, loop_.in_task(), refusal_raw_, refusal_raw_pending_, raw_dropped_,
                       refusal_inbox_, ports_.heartbeat, channel::kTunerRefusal,
                       ports_.config.process.lcm.bounds);
}

void MidTaskInbox::decode_kept() {
  auto decode_raw = [&](std::vector<std::uint8_t>& raw, bool& pending, auto& inbox,
                        const char* channel) {
    if (!pending) return;
    pending = false;
    using Message = typename std::decay_t<decltype(inbox)>::value_type;
    Message m;
    std::string why;
    if (decode_bounded(m, raw.data(), raw.size(), ports_.config.process.lcm.bounds, channel, why)) {
      inbox.push_back(std::move(m));
      return;
    }
    ports_.heartbeat.count_decode_error();
    fmt::print(stderr, "ffrig-controller: {}; ignored\n", why);
  };
  decode_raw(theta_raw_, theta_raw_pending_, theta_inbox_, channel::kTheta);
  decode_raw(refusal_raw_, refusal_raw_pending_, refusal_inbox_, channel::kTunerRefusal);
}

void MidTaskInbox::report_dropped() {
  if (raw_dropped_ > 0) {
    fmt::print(stderr,
               "ffrig-controller: {} theta/refusal messages arrived during a task and were "
               "dropped\n",
               raw_dropped_);
    raw_dropped_ = 0;
  }
}

}  // namespace ffrig::rig
