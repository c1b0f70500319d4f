// The multi-axis stage's theta sequence in-process (core only: MimoLoop, UpdateScheduler,
// estimate_mimo_update, check_update with the stacked limits), as JSON of hex floats, for the
// integration test that holds the multi-axis rig to it bit for bit. Each task runs every axis at
// once with the stacked theta; an update is applied if the guard accepts it.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "ffrig/config_file.hpp"
#include "ffrig/errors.hpp"
#include "ffrig/mimo_config.hpp"
#include "ffrig/mimo_estimator.hpp"
#include "ffrig/mimo_loop.hpp"
#include "ffrig/session.hpp"
#include "ffrig/update_limits.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: mimo_inprocess_thetas CONFIG\n";
    return 2;
  }
  try {
    const ffrig::RigConfig config = ffrig::load_rig_config(argv[1]);
    if (!config.mimo) throw ffrig::ConfigError(std::string(argv[1]) + ": no [[axes]]");
    const ffrig::MimoConfig& m = *config.mimo;
    const ffrig::MimoLoopModel model = ffrig::mimo_loop_model(m);
    const ffrig::EstimatorConfig estimator = ffrig::mimo_estimator_config(config);
    const ffrig::UpdateLimits limits = ffrig::mimo_limits(m, config.limits);
    const std::vector<std::string> names = model.cff.names(model.axis_names);
    ffrig::MimoLoop loop(*model.true_plant, model, ffrig::mimo_noise(config),
                         ffrig::mimo_reference_signals(config), config.seed);
    ffrig::UpdateScheduler scheduler(estimator.method);
    Eigen::VectorXd theta = ffrig::mimo_theta_init(m);
    auto hex = [](const Eigen::VectorXd& v) {
      std::string s;
      for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format("{}{:a}", i ? " " : "", v[i]);
      return s;
    };
    std::optional<ffrig::MimoTaskData> first;
    nlohmann::json tasks = nlohmann::json::array();
    for (std::int64_t j = 0; j < config.tasks; ++j) {
      ffrig::MimoTaskData data;
      loop.run_task(theta, j, 0, data);
      nlohmann::json t = {{"task", j}, {"theta_hex", hex(theta)}, {"update_due", false}};
      const auto due = scheduler.task_finished(j, theta);
      if (!due) {
        first = data;
      } else {
        const ffrig::MimoUpdate u =
            due->second >= 0 ? ffrig::estimate_mimo_update(model, estimator, *first, &data)
                             : ffrig::estimate_mimo_update(model, estimator, data);
        const ffrig::UpdateDecision d =
            ffrig::check_update(limits, theta, u.update.theta_next, names, u.update.std);
        t["update_due"] = true;
        t["accepted"] = d.accepted;
        if (!d.accepted) t["reason"] = d.reason;
        if (d.accepted) theta = u.update.theta_next;
      }
      tasks.push_back(t);
    }
    std::cout << nlohmann::json{{"tasks", tasks}, {"final_theta_hex", hex(theta)}}.dump(1) << "\n";
    return 0;
  } catch (const ffrig::Error& e) {
    std::cerr << "mimo_inprocess_thetas: " << e.what() << "\n";
    return 2;
  }
}
