#include "controller_node.hpp"

#include <fmt/format.h>
#include <ffrig_lcm/session_end_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>

#include "ffrig/errors.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/messages.hpp"
#include "ffrig/rig/shutdown.hpp"

namespace ffrig::rig {
namespace {

using Status = ffrig_lcm::task_end_t;  // its STATUS_* constants (lcmtypes/task_end_t.lcm)

// The summary's record of a task the loop ran.
TaskRecord task_record(const TaskResult& result) {
  TaskRecord t;
  t.task = result.end.task;
  t.theta = result.end.theta;
  t.end = records::task_end_record(result.end);
  t.latency_p999_us = result.latency_p999_us;
  t.behind_max_us = result.behind_max_us;
  return t;
}

}  // namespace

ControllerNode::ControllerNode(const LoadedConfig& config, lcm::LCM& lcm, Heartbeat& heartbeat,
                               const AuthSettings& auth)
    : ControllerNode(config, std::make_unique<RigBus>(lcm, ""), nullptr, heartbeat, auth, nullptr) {
}

ControllerNode::ControllerNode(const LoadedConfig& config, RigBus& bus, Heartbeat& heartbeat,
                               const AuthSettings& auth, const MimoAxisSetup* axis)
    : ControllerNode(config, nullptr, &bus, heartbeat, auth, axis) {}

ControllerNode::ControllerNode(const LoadedConfig& config, std::unique_ptr<RigBus> own_bus,
                               RigBus* bus, Heartbeat& heartbeat, const AuthSettings& auth,
                               const MimoAxisSetup* axis)
    : config_(config),
      own_bus_(std::move(own_bus)),
      bus_(bus ? *bus : *own_bus_),
      heartbeat_(heartbeat),
      label_(axis ? "ffrig-controller --axis " + axis->name() : "ffrig-controller"),
      signer_(auth),
      verifier_(auth, label_.c_str(), &heartbeat, config.process.lcm.bounds),
      ports_{config_, bus_, bus_.control(), heartbeat_, signer_, verifier_, axis},
      scheduler_(config.rig.estimator.method),
      blocks_(bus_, auth),
      loop_(ports_, auth, blocks_, kept_),
      peers_(ports_),
      inbox_(ports_, loop_),
      repair_(ports_, blocks_, kept_, loop_, peers_),
      intake_(ports_, inbox_, repair_, summary_) {
  validate(config_.rig);
  summary_.method = method_name(config_.rig.estimator.method);
  summary_.clock = clock_mode_name(config_.process.controller.clock);
  summary_.seed = config_.rig.seed;
  summary_.frozen = config_.process.controller.frozen;
  lcm::LCM& control = bus_.control();
  const int capacity = static_cast<int>(config.process.lcm.queue_capacity);
  // y(k) read by the loop's thread from its socket (direct_channel.hpp: one wake-up a sample).
  // A multi-axis rig: every axis's y(k) in one message of the plant's, on axis 0's bus.
  if (axis)
    bus_.direct(channel::kStageOutput, axis->stage_bus_url)
        .subscribe<TaskLoop, &TaskLoop::on_stage_output>(&loop_, capacity);
  else
    bus_.direct(channel::kPlantOutput).subscribe<TaskLoop, &TaskLoop::on_output>(&loop_, capacity);
  subscribe_c<PeerWatch, &PeerWatch::on_heartbeat>(
      control, std::string(channel::kHeartbeatPrefix) + ".*", &peers_, 1000);
  subscribe_c<MidTaskInbox, &MidTaskInbox::on_theta>(control, channel::kTheta, &inbox_, 1000);
  subscribe_c<MidTaskInbox, &MidTaskInbox::on_refusal>(control, channel::kTunerRefusal, &inbox_,
                                                       1000);
  subscribe_c<TaskRepair, &TaskRepair::on_repair_request>(control, channel::kRepairRequest,
                                                          &repair_, 1000);
  subscribe_c<TaskRepair, &TaskRepair::on_task_file>(control, channel::kTaskFile, &repair_, 1000);
}

// The order of a session: wait for the processes; then per task: progress file, the loop, the
// task end, the summary's record, the thetas that came mid-task refused, the task file settled,
// then the decision on the next theta (or none: unusable task, frozen, first task of a pair).
int ControllerNode::run() {
  const auto& cs = config_.process.controller;
  if (!peers_.wait_for_processes()) {
    heartbeat_.set_state(state::kNoProcesses);
    heartbeat_.beat_now();
    write_summary(false, true);
    publish_session_end(false, "processes missing at start-up ([controller] wait_for)");
    return 3;
  }
  fmt::print(
      "ffrig-controller: {} of {} tasks x {} samples, {} clock, method {}, theta = {}\n",
      cs.frozen ? "frozen evaluation ([controller] frozen: theta fixed, nothing tuned)" : "session",
      config_.rig.tasks, loop_.samples(), clock_mode_name(cs.clock),
      method_name(config_.rig.estimator.method), format_theta(intake_.theta()));
  std::fflush(stdout);
  loop_.warm_up();
  bool complete = true;
  std::string stopped_because;  // for the session end message
  for (std::int64_t task = resume_session(); task < config_.rig.tasks; ++task) {
    if (shutdown_requested()) {
      complete = false;
      stopped_because = "shut down (SIGINT/SIGTERM)";
      break;
    }
    write_progress(task + 1);  // the id is used from now on, even if this process dies
    const TaskResult result = loop_.run(task, intake_.theta(), intake_.theta_latency_us());
    const auto& end = result.end;
    signer_.publish(bus_.control(), channel::kTaskEnd, end);
    kept_.end = end;
    fmt::print(
        "ffrig-controller: task {} {}: {}/{} samples, theta = {}, rms(e) = {:.3e} m, {:.3f} s, "
        "u->y p50 {:.0f} us p99 {:.0f} us max {:.0f} us, late ticks {} (at most {:.0f} us behind), "
        "resends {}, loop allocations {}{}\n",
        task, end.status == Status::STATUS_COMPLETE ? "done" : "STOPPED", end.samples_closed,
        end.samples, format_theta(intake_.theta()), end.error_rms, end.duration_s,
        end.latency_p50_us, end.latency_p99_us, end.latency_max_us, end.overruns,
        result.behind_max_us, end.resends, end.loop_allocations,
        end.usable ? "" : "; unusable for tuning: " + end.reason);
    std::fflush(stdout);
    summary_.tasks.push_back(task_record(result));
    intake_.refuse_mid_task_arrivals();
    // theta messages arriving meanwhile wait in the inbox
    if (const auto settled = repair_.settle_task_file(end)) {
      summary_.tasks.back().repairs_sent = settled->repairs_sent;
      summary_.tasks.back().task_file_complete = settled->complete;
    }
    if (end.status == Status::STATUS_SHUTDOWN) {
      complete = false;
      stopped_because = fmt::format("task {} stopped: {}", task, end.reason);
      break;
    }
    if (!end.usable) {
      scheduler_.reset();
      if (end.status == Status::STATUS_PLANT_SILENT && !peers_.wait_for_plant(monotonic_ns())) {
        complete = false;
        stopped_because = fmt::format("the plant fell silent in task {} and did not return", task);
        break;
      }
      continue;
    }
    if (cs.frozen) {  // an evaluation: theta_init throughout, no update waited for or applied
      intake_.refuse_while_frozen(task);
      continue;
    }
    const auto due = scheduler_.task_finished(task, intake_.theta());
    if (!due) continue;  // m2: the first task of a pair; the next one runs with the same theta
    const AfterTask after = intake_.await_update(*due, result.last_sample_ns);
    if (after == AfterTask::kStop) {
      complete = false;
      stopped_because = fmt::format("no usable theta after task {} ([controller] no_theta)", task);
      break;
    }
    if (after == AfterTask::kConverged) {  // stop = "end": tuning is done, the session too
      fmt::print(
          "ffrig-controller: tuning converged after task {}; the session ends (stop = "
          "\"end\")\n",
          intake_.converged_after());
      break;
    }
  }
  heartbeat_.set_state(complete ? state::kSessionDone : state::kSessionStopped);
  heartbeat_.beat_now();
  fmt::print("ffrig-controller: session {}; final theta = {}\n",
             complete ? "complete" : "stopped early", format_theta(intake_.theta()));
  write_summary(complete, true);
  publish_session_end(complete, stopped_because);
  return complete ? 0 : 4;
}

std::int64_t ControllerNode::resume_session() {
  const std::string& path = config_.process.controller.summary;
  const auto theta_size = static_cast<std::size_t>(intake_.theta().size());
  const std::optional<UnfinishedSession> u = read_unfinished_session(path, theta_size);
  if (!u) return 0;
  intake_.resume_with(to_vector(u->theta));
  summary_.tasks = u->tasks;
  const std::int64_t next = u->next_task;
  std::int64_t last_logged = -1;
  for (const auto& t : summary_.tasks) last_logged = t.task;
  if (last_logged < next - 1) {
    TaskRecord died;  // the task the earlier controller stopped during
    died.task = next - 1;
    died.theta = to_std(intake_.theta());
    died.end.status = Status::STATUS_NO_TASK_END;
    died.end.usable = false;
    died.end.reason = "the controller stopped during the task";
    summary_.tasks.push_back(died);
  }
  repair_.resume_count(u->repairs_sent);
  fmt::print("ffrig-controller: resuming the session of {} at task {} with theta = {}\n", path,
             next, format_theta(intake_.theta()));
  std::fflush(stdout);
  summary_.next_task = next;
  return next;
}

void ControllerNode::write_progress(std::int64_t next_task) {
  summary_.next_task = next_task;
  write_summary(false, false);
}

void ControllerNode::write_summary(bool complete, bool finished) {
  summary_.complete = complete;
  summary_.finished = finished;
  summary_.repairs_sent = repair_.repairs_sent();
  summary_.final_theta = to_std(intake_.theta());
  summary_.converged_after = intake_.converged_after();
  rig::write_summary(config_.process.controller.summary, summary_);
}

void ControllerNode::publish_session_end(bool complete, const std::string& reason) {
  const UpdateCounts updates = summary_.updates();
  ffrig_lcm::session_end_t m{};
  m.utime = utime_now();
  m.complete = complete ? 1 : 0;
  m.reason = reason;
  m.tasks_planned = static_cast<std::int64_t>(config_.rig.tasks);
  m.tasks_run = static_cast<std::int64_t>(summary_.tasks.size());
  m.updates_applied = updates.applied;
  m.updates_refused = updates.refused;
  m.converged_after = intake_.converged_after();
  m.n_theta = static_cast<std::int32_t>(intake_.theta().size());
  m.final_theta = to_std(intake_.theta());
  m.frozen = config_.process.controller.frozen ? 1 : 0;
  signer_.publish(bus_.control(), channel::kSessionEnd, m);
}

}  // namespace ffrig::rig
