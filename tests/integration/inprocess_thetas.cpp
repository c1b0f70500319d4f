// The in-process engine's theta sequence as JSON (hex floats, exact), for the integration tests
// that compare it with the distributed rig bit for bit.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/session.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: inprocess_thetas CONFIG [METHOD]\n";
    return 2;
  }
  try {
    ffrig::RigConfig config = ffrig::load_rig_config(argv[1]);
    if (argc > 2) config.estimator.method = ffrig::parse_method(argv[2]);
    ffrig::InProcessSession session(config);
    auto hex = [](const Eigen::VectorXd& v) {
      std::string s;
      for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:a}", i ? " " : "", v[i]);
      return s;
    };
    nlohmann::json tasks = nlohmann::json::array();
    for (std::int64_t j = 0; j < config.tasks; ++j) {
      const ffrig::TaskOutcome t = session.run_next_task();
      tasks.push_back({{"task", t.task},
                       {"theta_hex", hex(t.theta)},
                       {"theta_after_hex", hex(t.theta_after)},
                       {"update_due", t.update_due},
                       {"accepted", t.decision.accepted}});
    }
    std::cout << nlohmann::json{{"tasks", tasks}, {"final_theta_hex", hex(session.theta())}}.dump(1)
              << "\n";
    return 0;
  } catch (const ffrig::Error& e) {
    std::cerr << "inprocess_thetas: " << e.what() << "\n";
    return 2;
  }
}
