// Google Benchmark of the study's hot paths: one task of the closed loop (controller and plant
// sample by sample) and one update of each method on that task's data.
#include <benchmark/benchmark.h>

#include "ffrig/closed_loop.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/session.hpp"

namespace {

using namespace ffrig;

struct Fixture {
  RigConfig rig = paper_setup();
  LoopModel model = loop_model(rig);
  TaskData first, second;
  Fixture() {
    FeedbackFeedforwardController c(rig.feedback, rig.basis, reference_signal(rig));
    PlantEmulator p(*model.true_plant, rig.noise, rig.feedback, rig.seed);
    // A converged iterate, as in most of a study's updates.
    const Eigen::VectorXd theta = rig.theta0 * (1.0 + 1e-4);
    run_task(c, p, theta, 0, 0, first);
    run_task(c, p, theta, 1, 0, second);
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_Task(benchmark::State& state) {
  const Fixture& f = fixture();
  FeedbackFeedforwardController c(f.rig.feedback, f.rig.basis, reference_signal(f.rig));
  PlantEmulator p(*f.model.true_plant, f.rig.noise, f.rig.feedback, f.rig.seed);
  TaskData out;
  std::int64_t task = 0;
  for (auto _ : state) {
    run_task(c, p, f.first.theta, task++, 0, out);
    benchmark::DoNotOptimize(out.e.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(f.rig.samples));
}
BENCHMARK(BM_Task)->Unit(benchmark::kMicrosecond);

void BM_Update(benchmark::State& state, Method method) {
  const Fixture& f = fixture();
  EstimatorConfig config = f.rig.estimator;
  config.method = method;
  for (auto _ : state) {
    Update u =
        estimate_update(f.model, config, f.first, method == Method::kMethod2 ? &f.second : nullptr);
    benchmark::DoNotOptimize(u.theta_next.data());
  }
}
BENCHMARK_CAPTURE(BM_Update, ls, Method::kLeastSquares)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Update, m1, Method::kMethod1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Update, m2, Method::kMethod2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Update, prop, Method::kProposed)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Update, opt, Method::kOptimal)->Unit(benchmark::kMicrosecond);

// One task plus its update through the session, as the study runs it.
void BM_SessionTask(benchmark::State& state, Method method) {
  RigConfig rig = paper_setup();
  rig.estimator.method = method;
  InProcessSession s(rig, 0);
  for (int i = 0; i < 4; ++i) s.run_next_task();  // converge first
  for (auto _ : state) benchmark::DoNotOptimize(s.run_next_task().theta_after.data());
}
BENCHMARK_CAPTURE(BM_SessionTask, m1, Method::kMethod1)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_SessionTask, prop, Method::kProposed)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
