// What ffrig-view's page shows, kept from the rig's verified messages (the listener decodes
// them, view_listener.hpp): theta per task with its 95 % interval, the decimated e(t) and r(t)
// of the running task and of the last one, rms(e) per task beside lambda_hat, each process's
// heartbeat (alive, late, gone) and the refusals and warnings as they came. Everything is
// bounded: the last kMaxTasks tasks, two envelopes of fixed size, kMaxEvents events,
// kMaxProcesses processes. No I/O, no LCM: the page's JSON comes from render().
#pragma once

#include <ffrig_lcm/heartbeat_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/task_start_t.hpp>
#include <ffrig_lcm/theta_decision_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <ffrig_lcm/tuner_refusal_t.hpp>

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "envelope.hpp"

namespace ffrig::view {

/// How a process's heartbeat looks at a moment.
enum class Liveness { kAlive, kLate, kGone, kFinished, kStopped };
const char* liveness_name(Liveness l);

struct ViewLimits {
  static constexpr std::size_t kMaxTasks = 1000;     ///< tasks kept (the oldest dropped)
  static constexpr std::size_t kMaxEvents = 200;     ///< refusals and warnings kept
  static constexpr std::size_t kMaxProcesses = 16;   ///< heartbeat senders kept
  static constexpr std::size_t kMaxTextBytes = 512;  ///< of any text shown (reasons, states)
};

class ViewModel {
 public:
  /// `theta0`: the true parameters where the config has them (empty: none, a custom plant).
  /// `heartbeat_period` [s]: late after 2 periods without a beat, gone after 6.
  ViewModel(std::vector<double> theta0, double heartbeat_period);

  void on_task_start(const ffrig_lcm::task_start_t& m);
  /// A servo sample (from a block or a single-sample message).
  void on_servo(const ffrig_lcm::servo_sample_t& s);
  void on_task_end(const ffrig_lcm::task_end_t& m);
  void on_update(const ffrig_lcm::theta_update_t& m);
  void on_decision(const ffrig_lcm::theta_decision_t& m);
  void on_refusal(const ffrig_lcm::tuner_refusal_t& m);
  /// `now_ns` [ns, monotonic]: when it came.
  void on_heartbeat(const ffrig_lcm::heartbeat_t& m, std::int64_t now_ns);
  /// The verifier refused a message (`what`: "on CHANNEL: reason"), or one did not decode.
  void on_bus_problem(const std::string& what, std::int64_t refused_total);

  /// Something the page should get at once (a task's end, an update, a decision) since the
  /// last render.
  bool urgent() const { return urgent_; }
  /// The page's JSON at `now_ns` [ns, monotonic] (the heartbeats' ages); clears urgent().
  std::string render(std::int64_t now_ns);

  Liveness liveness(const std::string& process, std::int64_t now_ns) const;
  std::size_t tasks_kept() const { return tasks_.size(); }
  std::size_t events_kept() const { return events_.size(); }
  const Envelope& running() const { return running_; }
  const Envelope& last() const { return last_; }

 private:
  struct TaskRow {
    std::int64_t task = -1, samples = 0, servo_seen = 0;
    std::vector<double> theta;
    double max_abs_e = 0.0;
    std::optional<ffrig_lcm::task_end_t> end;
    std::optional<ffrig_lcm::theta_update_t> update;
    std::optional<ffrig_lcm::theta_decision_t> decision;
    std::optional<std::string> refusal;
  };
  struct ProcessRow {
    ffrig_lcm::heartbeat_t last;
    std::int64_t beats = 0, seen_ns = 0;
  };
  struct Event {
    std::int64_t utime = 0;
    std::string kind, text;
  };
  TaskRow& task(std::int64_t id);
  void event(std::int64_t utime, const char* kind, const std::string& text);
  std::string task_line(const TaskRow& t) const;

  std::vector<double> theta0_;
  double heartbeat_period_;
  std::vector<std::string> theta_names_;
  std::string method_, clock_;
  double Ts_ = 0.0;
  std::map<std::int64_t, TaskRow> tasks_;
  Envelope running_, last_;
  std::map<std::string, ProcessRow> processes_;
  std::deque<Event> events_;
  std::int64_t events_total_ = 0, refused_total_ = 0;
  bool urgent_ = false;
};

}  // namespace ffrig::view
