// A stand-in tuner for the integration tests: after the task end of a given task it publishes
// crafted theta messages (wrong task, non-finite, out of bounds, garbage bytes, good), so that
// the controller's checks can be exercised on a real bus. It holds the bus key (it stands in for
// a process of the rig), so its messages pass authentication and reach the controller's checks.
//   rig_probe URL METHOD KEY_FILE SESSION_ID STEP...   with STEP = TASK:KIND, KIND one of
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

#include "ffrig/rig/auth.hpp"

namespace {

using ffrig::rig::Signer;

struct Probe {
  lcm::LCM* lcm;
  Signer* signer;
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
      std::uint8_t junk[128] = "this is not a theta_update_t";
      signer->publish_encoded(*lcm, "FFRIG_THETA", junk, 29, sizeof junk);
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
    signer->publish(*lcm, "FFRIG_THETA", m);
    std::printf("sent %s after task %ld\n", kind.c_str(), static_cast<long>(end.task));
    std::fflush(stdout);
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: rig_probe URL METHOD KEY_FILE SESSION_ID TASK:KIND...\n");
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) return 3;
  ffrig::rig::AuthSettings auth;
  auth.key = ffrig::rig::load_key_file(argv[3]);
  auth.session = ffrig::rig::parse_session_id(argv[4]);
  Signer signer(auth);
  Probe probe{&lcm, &signer, argv[2], {}};
  for (int i = 5; i < argc; ++i) {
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
      std::uint8_t beat[128] = "probe";  // the controller only reads the channel (and the tag)
      signer.publish_encoded(lcm, "FFRIG_HEARTBEAT_TUNER", beat, 5, sizeof beat);
      last_beat = std::chrono::steady_clock::now();
    }
    lcm.handleTimeout(50);
  }
  return probe.next == probe.steps.size() ? 0 : 1;
}
