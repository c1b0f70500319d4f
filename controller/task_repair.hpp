// The controller's part in surviving faults (docs/rig/faults.md): after each task it answers the
// logger's repair requests with the kept task (byte for byte the first sends) until the logger
// announces the task file, and publishes the task end again when an announcement or a theta
// does not come. Everything here runs between tasks; its handlers ignore the bus while a task
// runs.
#pragma once

#include <lcm/lcm.h>
#include <ffrig_lcm/repair_request_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>

#include <cstdint>
#include <optional>
#include <vector>

#include "controller_ports.hpp"
#include "kept_task.hpp"
#include "peer_watch.hpp"
#include "servo_blocks.hpp"
#include "task_loop.hpp"

namespace ffrig::rig {

/// The logger's announcement of a task's file, as settle_task_file saw it.
struct TaskFileSettled {
  std::int64_t repairs_sent = 0;  // servo samples sent again for this task
  bool complete = false;          // the logger's file holds every sample
};

class TaskRepair {
 public:
  TaskRepair(ControllerPorts ports, ServoBlocks& blocks, const KeptTask& kept, const TaskLoop& loop,
             const PeerWatch& peers);

  /// LCM handlers of FFRIG_REPAIR_REQ and FFRIG_TASK_FILE: never throw; nothing mid-task.
  void on_repair_request(const lcm_recv_buf_t* rb, const char* channel) noexcept;
  void on_task_file(const lcm_recv_buf_t* rb, const char* channel) noexcept;

  /// After a task end: waits for the logger's announcement of the task file (if a logger is on
  /// the bus), sending the kept samples again that it asks for and the task end again if no
  /// announcement comes, up to [controller] task_file_timeout. The announcement, if it came.
  std::optional<TaskFileSettled> settle_task_file(const ffrig_lcm::task_end_t& end);
  /// While waiting for a theta: none for theta_reask_after: the task end goes out again, the
  /// logger announces the file again and the tuner answers again.
  void reask_theta(std::int64_t& next_reask_ns);

  /// Servo samples sent again in the session (a resumed session starts from its count).
  std::int64_t repairs_sent() const { return repairs_sent_; }
  void resume_count(std::int64_t repairs_sent) { repairs_sent_ = repairs_sent; }

 private:
  /// Answers the repair requests received so far for the kept task.
  void answer_repairs();

  ControllerPorts ports_;
  ServoBlocks& blocks_;
  const KeptTask& kept_;
  const TaskLoop& loop_;
  const PeerWatch& peers_;
  std::vector<ffrig_lcm::repair_request_t> repair_inbox_;
  std::int64_t task_file_seen_ = -1;  // last task the logger announced a file for
  bool task_file_complete_ = false;   // ... and whether it said complete
  std::int64_t repairs_sent_ = 0, ends_resent_ = 0, starts_resent_ = 0;
};

}  // namespace ffrig::rig
