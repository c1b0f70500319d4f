// A stand-in tuner for the integration tests: after the task end of a given task it publishes
// crafted theta messages (wrong task, non-finite, out of bounds, garbage bytes, good), so that
// the controller's checks can be exercised on a real bus.
//   rig_probe URL METHOD STEP...   with STEP = TASK:KIND, KIND one of
//     wrong_task, nan, inf, high, wrong_prev, garbage, good
// Exits after the last step has been sent (or after 60 s).
#include <ffrig_lcm/task_end_t.hpp>
#include <ffrig_lcm/theta_update_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

struct Probe {
  lcm::LCM* lcm;
  std::string method;
  std::vector<std::pair<long, std::string>> steps;
  std::size_t next = 0;

  void on_end(const lcm::ReceiveBuffer*, const std::string&, const ffrig_lcm::task_end_t* end) {
    while (next < steps.size() && steps[next].first == end->task) {
      send(*end, steps[next].second);
      ++next;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  void send(const ffrig_lcm::task_end_t& end, const std::string& kind) {
    if (kind == "garbage") {
      const char junk[] = "this is not a theta_update_t";
      lcm->publish("FFRIG_THETA", junk, sizeof junk);
      std::printf("sent garbage after task %ld\n", static_cast<long>(end.task));
      std::fflush(stdout);
      return;
    }
    ffrig_lcm::theta_update_t m{};
    m.utime = 0;
    m.task = end.task;
    m.second_task = -1;
    m.method = method;
    m.source = "rig_probe";
    m.n_theta = end.n_theta;
    m.theta_prev = end.theta;
    m.theta_next = end.theta;
    for (double& v : m.theta_next) v *= 1.01;
    if (kind == "wrong_task") m.task = end.task + 100;
    if (kind == "nan") m.theta_next[0] = std::numeric_limits<double>::quiet_NaN();
    if (kind == "inf") m.theta_next[1] = std::numeric_limits<double>::infinity();
    if (kind == "high") m.theta_next[0] = 5000.0;
    if (kind == "wrong_prev") m.theta_prev[0] += 1.0;
    const auto n = static_cast<std::size_t>(m.n_theta);
    m.delta.assign(n, 0.0);
    m.covariance.assign(n, std::vector<double>(n, 0.0));
    m.std.assign(n, 0.0);
    m.ci95_low = m.theta_next;
    m.ci95_high = m.theta_next;
    m.samples = end.samples;
    m.bootstrap_steps = 1;
    m.bootstrap_converged = 1;
    m.n_warnings = 0;
    lcm->publish("FFRIG_THETA", &m);
    std::printf("sent %s after task %ld\n", kind.c_str(), static_cast<long>(end.task));
    std::fflush(stdout);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: rig_probe URL METHOD TASK:KIND...\n");
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) return 3;
  Probe probe{&lcm, argv[2], {}};
  for (int i = 3; i < argc; ++i) {
    const std::string s = argv[i];
    const auto colon = s.find(':');
    probe.steps.emplace_back(std::stol(s.substr(0, colon)), s.substr(colon + 1));
  }
  lcm.subscribe("FFRIG_TASK_END", &Probe::on_end, &probe);
  // Stand in for the tuner's heartbeat so that the controller starts.
  const auto t0 = std::chrono::steady_clock::now();
  auto last_beat = t0 - std::chrono::seconds(1);
  while (probe.next < probe.steps.size() &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    if (std::chrono::steady_clock::now() - last_beat > std::chrono::milliseconds(200)) {
      lcm.publish("FFRIG_HEARTBEAT_TUNER", "probe", 5);  // the controller only reads the channel
      last_beat = std::chrono::steady_clock::now();
    }
    lcm.handleTimeout(50);
  }
  return probe.next == probe.steps.size() ? 0 : 1;
}
