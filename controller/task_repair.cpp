#include "task_repair.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/task_file_t.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/repair.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {
TaskRepair::TaskRepair(ControllerPorts ports, ServoBlocks& blocks, const KeptTask& kept,
                       const TaskLoop& loop, const PeerWatch& peers)
    : ports_(ports), blocks_(blocks), kept_(kept), loop_(loop), peers_(peers) {}

void TaskRepair::on_repair_request(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  if (loop_.in_task()) return;  // the logger asks only after a task end; nothing to decode
  ports_.heartbeat.count_received();
  lcm_recv_buf_t payload;
  if (!ports_.verifier.accept(rb, channel, payload)) return;  // only the rig's logger asks
  try {
    ffrig_lcm::repair_request_t m{};
    const std::string bad = decode_repair_request(payload.data, payload.data_size, m);
    if (!bad.empty()) {
      ports_.heartbeat.count_decode_error();
      fmt::print(stderr, "ffrig-controller: a repair request on {} is ignored: {}\n",
                 channel::kRepairRequest, bad);
      return;
    }
    repair_inbox_.push_back(std::move(m));
  } catch (const std::exception& e) {
    ports_.heartbeat.count_decode_error();
    fmt::print(stderr, "ffrig-controller: a repair request on {} is corrupt ({}); ignored\n",
               channel::kRepairRequest, e.what());
  }
}

void TaskRepair::on_task_file(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  if (loop_.in_task()) return;
  ports_.heartbeat.count_received();
  lcm_recv_buf_t payload;
  if (!ports_.verifier.accept(rb, channel, payload)) return;
  try {
    ffrig_lcm::task_file_t m{};
    if (m.decode(payload.data, 0, static_cast<int>(payload.data_size)) < 0) {
      ports_.heartbeat.count_decode_error();
      return;
    }
    task_file_seen_ = m.task;
    task_file_complete_ = m.complete != 0;
  } catch (const std::exception&) {
    ports_.heartbeat.count_decode_error();
  }
}

void TaskRepair::answer_repairs() {
  const std::int64_t task = kept_.end.task;
  const std::int64_t closed = kept_.end.samples_closed;
  for (const auto& r : repair_inbox_) {
    if (r.task != task) {
      fmt::print(stderr,
                 "ffrig-controller: repair request for task {} ignored: only the samples of task "
                 "{} are kept\n",
                 r.task, task);
      continue;
    }
    if (r.need_start) {
      ports_.signer.publish(ports_.control, channel::kTaskStart, kept_.start);
      ports_.signer.publish(ports_.control, channel::kTaskEnd, kept_.end);
      ++starts_resent_;
    }
    for (std::int32_t i = 0; i < r.n_ranges; ++i) {
      const std::int64_t first = std::max<std::int64_t>(r.first[static_cast<std::size_t>(i)], 0);
      const std::int64_t last = std::min(r.last[static_cast<std::size_t>(i)], closed - 1);
      for (std::int64_t k = first; k <= last; ++k) {
        // The same samples as the first sends, in blocks of their own with trailers of their
        // own (new sequence numbers: the logger's verifier refuses a repeated one as a replay).
        blocks_.add(kept_.samples[static_cast<std::size_t>(k)]);
        if (blocks_.full()) blocks_.send(task);
        ++repairs_sent_;
      }
    }
    blocks_.send(task);
  }
  repair_inbox_.clear();
}

std::optional<TaskFileSettled> TaskRepair::settle_task_file(const ffrig_lcm::task_end_t& end) {
  const auto& cs = ports_.config.process.controller;
  if (peers_.seen_ns(Peer::kLogger) == 0 || cs.task_file_timeout <= 0)
    return std::nullopt;  // no logger on this bus
  ports_.heartbeat.set_state(state::kWaitingForTaskFile);
  const std::int64_t t0 = monotonic_ns();
  const std::int64_t deadline = t0 + seconds_ns(cs.task_file_timeout);
  std::int64_t next_end = t0 + seconds_ns(cs.end_resend_after);
  const std::int64_t repairs_before = repairs_sent_;
  for (;;) {
    answer_repairs();
    if (task_file_seen_ == end.task) break;
    if (shutdown_requested()) return std::nullopt;
    const std::int64_t now = monotonic_ns();
    if (now >= deadline) {
      fmt::print(stderr,
                 "ffrig-controller: task {}: no announcement of its file on {} within {} s "
                 "([controller] task_file_timeout); going on without it\n",
                 end.task, channel::kTaskFile, cs.task_file_timeout);
      ports_.heartbeat.set_last_error(fmt::format("task {}: no task file announced", end.task));
      return std::nullopt;
    }
    if (now >= next_end) {
      ports_.signer.publish(ports_.control, channel::kTaskEnd, end);  // lost, or still repairing
      ++ends_resent_;
      next_end = now + seconds_ns(cs.end_resend_after);
    }
    ports_.bus.handle_within(5'000'000);
  }
  if (repairs_sent_ > repairs_before) {
    fmt::print(
        "ffrig-controller: task {}: {} servo samples sent again for the logger; its file "
        "is {}\n",
        end.task, repairs_sent_ - repairs_before,
        task_file_complete_ ? "complete" : "still incomplete");
    std::fflush(stdout);
  }
  return TaskFileSettled{repairs_sent_ - repairs_before, task_file_complete_};
}

void TaskRepair::reask_theta(std::int64_t& next_reask_ns) {
  const std::int64_t now = monotonic_ns();
  if (now < next_reask_ns) return;
  ports_.signer.publish(ports_.control, channel::kTaskEnd, kept_.end);
  ++ends_resent_;
  fmt::print(stderr, "ffrig-controller: no theta yet after task {}: task end published again\n",
             kept_.end.task);
  next_reask_ns = now + seconds_ns(ports_.config.process.controller.theta_reask_after);
}

}  // namespace ffrig::rig
