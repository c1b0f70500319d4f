#include "ffrig/closed_loop.hpp"

namespace ffrig {

void run_task(FeedbackFeedforwardController& controller, PlantEmulator& plant,
              const Eigen::VectorXd& theta, std::int64_t task, std::uint64_t realization,
              TaskData& out) {
  const std::size_t n = controller.samples_per_task();
  controller.begin_task(theta);
  plant.begin_task(static_cast<std::uint64_t>(task), realization);
  out.task = task;
  out.theta = theta;
  out.r.resize(n);
  out.u.resize(n);
  out.y.resize(n);
  out.e.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double u = controller.control();
    controller.measure(plant.respond(u));
    const ServoSample& s = controller.last();
    out.r[k] = s.r;
    out.u[k] = s.u;
    out.y[k] = s.y;
    out.e[k] = s.e;
  }
}

}  // namespace ffrig
