// The theta updates and tuner refusals the controller receives, waiting to be judged. Between
// tasks a message is decoded at once into its inbox; while a task runs it is kept raw in one slot
// per channel (capacity reserved: the loop allocates nothing) and decoded after the task. A
// second message in a full slot is dropped and counted.
#pragma once

#include <lcm/lcm.h>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <cstdint>
#include <vector>

#include "controller_ports.hpp"
#include "task_loop.hpp"

namespace ffrig::rig {

class MidTaskInbox {
 public:
  MidTaskInbox(ControllerPorts ports, const TaskLoop& loop);

  /// LCM handlers of FFRIG_THETA and FFRIG_TUNER_REFUSAL: never throw, never allocate while a
  /// task runs.
  void on_theta(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_refusal(const lcm_recv_buf_t* rb, const char* channel) noexcept;

  /// After a task: decodes what its slots kept into the inboxes (a message that does not decode
  /// is named on stderr and counted).
  void decode_kept();
  /// After decode_kept: says on stderr how many messages the full slots dropped, then forgets.
  void report_dropped();
  /// The task that ran when the theta slot was filled (-1 before any).
  std::int64_t arrived_during_task() const { return arrived_during_task_; }

  std::vector<ffrig_lcm::theta_update_t>& thetas() { return theta_inbox_; }
  std::vector<ffrig_lcm::tuner_refusal_t>& refusals() { return refusal_inbox_; }
  void clear() {
    theta_inbox_.clear();
    refusal_inbox_.clear();
  }

 private:
  ControllerPorts ports_;
  const TaskLoop& loop_;
  std::vector<std::uint8_t> theta_raw_, refusal_raw_;
  bool theta_raw_pending_ = false, refusal_raw_pending_ = false;
  std::int64_t raw_dropped_ = 0;
  std::vector<ffrig_lcm::theta_update_t> theta_inbox_;
  std::vector<ffrig_lcm::tuner_refusal_t> refusal_inbox_;
  std::int64_t arrived_during_task_ = -1;  // task that ran when the raw slot was filled
};

}  // namespace ffrig::rig
