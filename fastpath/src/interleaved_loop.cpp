#include "ffrig/interleaved_loop.hpp"

namespace ffrig {

void run_tasks(const LoopLane* lanes, std::size_t count) {
  std::size_t n = 0;
  for (std::size_t l = 0; l < count; ++l) {
    const LoopLane& a = lanes[l];
    const std::size_t len = a.controller->samples_per_task();
    if (l > 0 && len != n) {  // different lengths: one after the other
      for (std::size_t i = 0; i < count; ++i)
        run_task(*lanes[i].controller, *lanes[i].plant, *lanes[i].theta, lanes[i].task,
                 lanes[i].realization, *lanes[i].out);
      return;
    }
    n = len;
  }
  for (std::size_t l = 0; l < count; ++l) {
    const LoopLane& a = lanes[l];
    a.controller->begin_task(*a.theta);
    a.plant->begin_task(static_cast<std::uint64_t>(a.task), a.realization);
    a.out->task = a.task;
    a.out->theta = *a.theta;
    a.out->r.resize(n);
    a.out->u.resize(n);
    a.out->y.resize(n);
    a.out->e.resize(n);
  }
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t l = 0; l < count; ++l) {
      const LoopLane& a = lanes[l];
      const double u = a.controller->control();
      a.controller->measure(a.plant->respond(u));
      const ServoSample& s = a.controller->last();
      a.out->r[k] = s.r;
      a.out->u[k] = s.u;
      a.out->y[k] = s.y;
      a.out->e[k] = s.e;
    }
  }
}

}  // namespace ffrig
