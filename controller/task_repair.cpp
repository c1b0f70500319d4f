// The controller's part in surviving faults (README.md, "Faults"): after each task it keeps the
// task's start, end and servo samples, answers the logger's repair requests with them (byte for
// byte the first sends) until the logger announces the task file, publishes the task end again
// when an announcement or a theta does not come, and resumes an unfinished session after a
// restart. Everything here runs between tasks; the handlers ignore the bus while a task runs.
#include <fmt/format.h>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_file_t.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "controller_node.hpp"
#include "ffrig/regular_file.hpp"
#include "ffrig/rig/bus.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/repair.hpp"

namespace ffrig::rig {
namespace {

std::int64_t ns_of(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

}  // namespace

void ControllerNode::on_repair_request(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  if (in_task_) return;  // the logger asks only after a task end; nothing to decode mid-task
  heartbeat_.count_received();
  lcm_recv_buf_t payload;
  if (!verifier_.accept(rb, channel, payload)) return;  // only the rig's logger asks for repairs
  try {
    ffrig_lcm::repair_request_t m{};
    const std::string bad = decode_repair_request(payload.data, payload.data_size, m);
    if (!bad.empty()) {
      heartbeat_.count_decode_error();
      fmt::print(stderr, "ffrig-controller: a repair request on {} is ignored: {}\n",
                 channel::kRepairRequest, bad);
      return;
    }
    repair_inbox_.push_back(std::move(m));
  } catch (const std::exception& e) {
    heartbeat_.count_decode_error();
    fmt::print(stderr, "ffrig-controller: a repair request on {} is corrupt ({}); ignored\n",
               channel::kRepairRequest, e.what());
  }
}

void ControllerNode::on_task_file(const lcm_recv_buf_t* rb, const char* channel) noexcept {
  if (in_task_) return;
  heartbeat_.count_received();
  lcm_recv_buf_t payload;
  if (!verifier_.accept(rb, channel, payload)) return;
  try {
    ffrig_lcm::task_file_t m{};
    if (m.decode(payload.data, 0, static_cast<int>(payload.data_size)) < 0) {
      heartbeat_.count_decode_error();
      return;
    }
    task_file_seen_ = m.task;
    task_file_complete_ = m.complete != 0;
  } catch (const std::exception&) {
    heartbeat_.count_decode_error();
  }
}

void ControllerNode::answer_repairs() {
  const std::int64_t task = kept_end_.task;
  const std::int64_t closed = kept_end_.samples_closed;
  for (const auto& r : repair_inbox_) {
    if (r.task != task) {
      fmt::print(stderr,
                 "ffrig-controller: repair request for task {} ignored: only the samples of task "
                 "{} are kept\n",
                 r.task, task);
      continue;
    }
    if (r.need_start) {
      signer_.publish(lcm_, channel::kTaskStart, kept_start_);
      signer_.publish(lcm_, channel::kTaskEnd, kept_end_);
      ++starts_resent_;
    }
    for (std::int32_t i = 0; i < r.n_ranges; ++i) {
      const std::int64_t first = std::max<std::int64_t>(r.first[static_cast<std::size_t>(i)], 0);
      const std::int64_t last = std::min(r.last[static_cast<std::size_t>(i)], closed - 1);
      for (std::int64_t k = first; k <= last; ++k) {
        // The same samples as the first sends, in blocks of their own with trailers of their
        // own (new sequence numbers: the logger's verifier refuses a repeated one as a replay).
        add_to_block(kept_[static_cast<std::size_t>(k)]);
        if (block_full()) send_block(task);
        ++repairs_sent_;
      }
    }
    send_block(task);
  }
  repair_inbox_.clear();
}

void ControllerNode::settle_task_file(const ffrig_lcm::task_end_t& end) {
  const auto& cs = config_.process.controller;
  if (seen_ns_[1] == 0 || cs.task_file_timeout <= 0) return;  // no logger on this bus
  heartbeat_.set_state(state::kWaitingForTaskFile);
  const std::int64_t t0 = monotonic_ns();
  const std::int64_t deadline = t0 + ns_of(cs.task_file_timeout);
  std::int64_t next_end = t0 + ns_of(cs.end_resend_after);
  const std::int64_t repairs_before = repairs_sent_;
  for (;;) {
    answer_repairs();
    if (task_file_seen_ == end.task) break;
    if (shutdown_requested()) return;
    const std::int64_t now = monotonic_ns();
    if (now >= deadline) {
      fmt::print(stderr,
                 "ffrig-controller: task {}: no announcement of its file on {} within {} s "
                 "([controller] task_file_timeout); going on without it\n",
                 end.task, channel::kTaskFile, cs.task_file_timeout);
      heartbeat_.set_last_error(fmt::format("task {}: no task file announced", end.task));
      return;
    }
    if (now >= next_end) {
      signer_.publish(lcm_, channel::kTaskEnd, end);  // lost, or the logger is still repairing
      ++ends_resent_;
      next_end = now + ns_of(cs.end_resend_after);
    }
    bus_.handle_within(5'000'000);
  }
  if (repairs_sent_ > repairs_before) {
    fmt::print(
        "ffrig-controller: task {}: {} servo samples sent again for the logger; its file "
        "is {}\n",
        end.task, repairs_sent_ - repairs_before,
        task_file_complete_ ? "complete" : "still incomplete");
    std::fflush(stdout);
  }
  if (!summary_tasks_.empty()) {
    summary_tasks_.back()["repairs_sent"] = repairs_sent_ - repairs_before;
    summary_tasks_.back()["task_file_complete"] = task_file_complete_;
  }
}

void ControllerNode::reask_theta(std::int64_t& next_reask_ns) {
  const std::int64_t now = monotonic_ns();
  if (now < next_reask_ns) return;
  signer_.publish(lcm_, channel::kTaskEnd, kept_end_);
  ++ends_resent_;
  fmt::print(stderr, "ffrig-controller: no theta yet after task {}: task end published again\n",
             kept_end_.task);
  next_reask_ns = now + ns_of(config_.process.controller.theta_reask_after);
}

bool ControllerNode::repeated_theta(const ffrig_lcm::theta_update_t& m) {
  // The tuner sends an answer again byte for byte; any other message for the same task is
  // judged on its own.
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  const std::pair<std::int64_t, std::uint64_t> id{m.task, fnv1a64(bytes.data(), bytes.size())};
  if (seen_thetas_.insert(id).second) return false;
  fmt::print(stderr, "ffrig-controller: theta from task {} again (already decided): ignored\n",
             m.task);
  return true;
}

std::int64_t ControllerNode::resume_session() {
  const std::string& path = config_.process.controller.summary;
  if (path.empty()) return 0;
  if (!std::filesystem::exists(path)) return 0;  // a new session
  nlohmann::json j;
  try {
    // regular_file.hpp: a FIFO or folder there is named, not waited on or read as huge.
    j = nlohmann::json::parse(read_regular_file(path, std::int64_t{1} << 30));
  } catch (const std::exception& e) {
    throw ConfigError(
        fmt::format("{}: cannot resume the session from it: {}; move it away to "
                    "start a new session",
                    path, e.what()));
  }
  if (j.value("finished", true)) return 0;  // a finished session: a new one replaces it
  try {
    const auto next = j.at("next_task").get<std::int64_t>();
    const auto hex = j.at("final_theta_hex").get<std::string>();
    std::istringstream words(hex);
    std::vector<double> theta;
    for (std::string w; words >> w;) theta.push_back(std::strtod(w.c_str(), nullptr));
    if (static_cast<Eigen::Index>(theta.size()) != theta_.size())
      throw ConfigError(fmt::format("final_theta_hex holds {} values, the basis {}", theta.size(),
                                    theta_.size()));
    theta_ = to_vector(theta);
    summary_tasks_ = j.at("tasks");
    std::int64_t last_logged = -1;
    for (const auto& t : summary_tasks_) last_logged = t.at("task").get<std::int64_t>();
    if (last_logged < next - 1)
      summary_tasks_.push_back({{"task", next - 1},
                                {"theta", to_std(theta_)},
                                {"status", ffrig_lcm::task_end_t::STATUS_NO_TASK_END},
                                {"usable", false},
                                {"reason", "the controller stopped during the task"}});
    repairs_sent_ = j.value("repairs_sent", std::int64_t{0});
    fmt::print("ffrig-controller: resuming the session of {} at task {} with theta = {}\n", path,
               next, format_theta(theta_));
    std::fflush(stdout);
    next_task_ = next;
    return next;
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(fmt::format("{}: cannot resume the session from it: {}", path, e.what()));
  }
}

void ControllerNode::write_progress(std::int64_t next_task) {
  next_task_ = next_task;
  writing_progress_ = true;
  write_summary(false);
  writing_progress_ = false;
}

}  // namespace ffrig::rig
