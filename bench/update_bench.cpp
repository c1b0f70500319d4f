// Google Benchmark of the study's hot paths: one task of the closed loop (controller and plant
// sample by sample), one update of each method on that task's data, and batches of B updates
// in lockstep (estimate_updates).
#include <benchmark/benchmark.h>

#include "ffrig/closed_loop.hpp"
#include "ffrig/estimator.hpp"
#include "ffrig/filter.hpp"
#include "ffrig/filter_lanes.hpp"
#include "ffrig/rig_config.hpp"
#include "ffrig/session.hpp"

namespace {

using namespace ffrig;

constexpr int kMaxLanes = 8;

struct Fixture {
  RigConfig rig = paper_setup();
  LoopModel model = loop_model(rig);
  TaskData first, second;
  // Lane l: realization l near convergence with its own theta, as a study's lockstep batch.
  std::vector<TaskData> lane_first, lane_second;
  Fixture() {
    FeedbackFeedforwardController c(rig.feedback, rig.basis, reference_signal(rig));
    PlantEmulator p(*model.true_plant, rig.noise, rig.feedback, rig.seed);
    // A converged iterate, as in most of a study's updates.
    const Eigen::VectorXd theta = rig.theta0 * (1.0 + 1e-4);
    run_task(c, p, theta, 0, 0, first);
    run_task(c, p, theta, 1, 0, second);
    lane_first.resize(kMaxLanes);
    lane_second.resize(kMaxLanes);
    for (int l = 0; l < kMaxLanes; ++l) {
      const Eigen::VectorXd t = rig.theta0 * (1.0 + 1e-4 * (l + 1));
      const auto realization = static_cast<std::uint64_t>(l);
      run_task(c, p, t, 0, realization, lane_first[static_cast<std::size_t>(l)]);
      run_task(c, p, t, 1, realization, lane_second[static_cast<std::size_t>(l)]);
    }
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

// The estimators' filter g(theta) y (order 7) on range(0) signals side by side; items =
// samples of all lanes.
void BM_DeltaLanes(benchmark::State& state) {
  const Fixture& f = fixture();
  const TransferFunction g = inverse_loop_filter(f.model, f.first.theta);
  std::vector<double> b, a;
  const int order = delta_coefficients(g, b, a);
  const auto lanes = static_cast<std::size_t>(state.range(0));
  const std::size_t len = f.first.y.size();
  std::vector<std::vector<double>> y(lanes, std::vector<double>(len));
  std::vector<DeltaLane> jobs(lanes);
  for (std::size_t l = 0; l < lanes; ++l)
    jobs[l] = {b.data(), a.data(), f.lane_first[l % kMaxLanes].y.data(), y[l].data()};
  for (auto _ : state) {
    delta_filter_lanes(order, len, jobs.data(), lanes);
    benchmark::DoNotOptimize(y[0].data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(lanes * len));
}
BENCHMARK(BM_DeltaLanes)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);

// B updates of realizations in lockstep through estimate_updates (range(0) = B), with a cache
// kept across calls as a study worker keeps it; items = lane updates, so items_per_second is
// the per-lane throughput and time / B the per-lane time.
void BM_UpdateBatch(benchmark::State& state, Method method) {
  const Fixture& f = fixture();
  EstimatorConfig config = f.rig.estimator;
  config.method = method;
  const auto lanes = static_cast<std::size_t>(state.range(0));
  std::vector<UpdateRequest> requests(lanes);
  for (std::size_t l = 0; l < lanes; ++l)
    requests[l] = {&f.lane_first[l], method == Method::kMethod2 ? &f.lane_second[l] : nullptr};
  std::vector<UpdateAttempt> out(lanes);
  EstimatorCache cache;
  for (auto _ : state) {
    estimate_updates(f.model, config, requests.data(), lanes, cache, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  for (const auto& a : out)
    if (!a.update) state.SkipWithError("a lane failed");
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(lanes));
}
#define FFRIG_BATCH(name, method)                 \
  BENCHMARK_CAPTURE(BM_UpdateBatch, name, method) \
      ->Arg(1)                                    \
      ->Arg(4)                                    \
      ->Arg(8)                                    \
      ->Unit(benchmark::kMicrosecond)
FFRIG_BATCH(ls, Method::kLeastSquares);
FFRIG_BATCH(m1, Method::kMethod1);
FFRIG_BATCH(m2, Method::kMethod2);
FFRIG_BATCH(prop, Method::kProposed);
FFRIG_BATCH(opt, Method::kOptimal);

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
