// The rational basis's fast path (fastpath/src/rational_batched.cpp) against its reference
// (core's estimate_rational_update, one request at a time): B requests of the two-mass stage
// (realizations with their own theta near theta0, as a study's lockstep batch), each method.
// Medians of repetitions, all run in this one invocation; the ratios fast/reference are printed
// at the end.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "../tests/unit/two_mass_setup.hpp"
#include "ffrig/batched_estimator.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/rational_batched.hpp"
#include "ffrig/rational_estimator.hpp"
#include "ffrig/session.hpp"
#include "median_runs.hpp"

namespace {

using namespace ffrig;

constexpr int kLanes = 4;

struct Fixture {
  RigConfig rig = test::two_mass_setup();
  LoopModel model = loop_model(rig);
  std::vector<TaskData> first, second;
  std::vector<UpdateRequest> requests;
  Fixture() {
    FeedbackFeedforwardController c(rig.feedback, rig.basis, reference_signal(rig));
    PlantEmulator p(*model.true_plant, rig.noise, rig.feedback, rig.seed, extended_plant(rig));
    first.resize(kLanes);
    second.resize(kLanes);
    for (int l = 0; l < kLanes; ++l) {
      const Eigen::VectorXd t = rig.theta0 * (1.0 + 1e-3 * (l + 1));
      const auto realization = static_cast<std::uint64_t>(l);
      run_task(c, p, t, 0, realization, first[static_cast<std::size_t>(l)]);
      run_task(c, p, t, 1, realization, second[static_cast<std::size_t>(l)]);
    }
    for (int l = 0; l < kLanes; ++l)
      requests.push_back(
          {&first[static_cast<std::size_t>(l)], &second[static_cast<std::size_t>(l)]});
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

EstimatorConfig with_method(Method m) {
  EstimatorConfig config = fixture().rig.estimator;
  config.method = m;
  return config;
}

void BM_Reference(benchmark::State& state, Method method) {
  const Fixture& f = fixture();
  const EstimatorConfig config = with_method(method);
  for (auto _ : state)
    for (const UpdateRequest& r : f.requests) {
      Update u = estimate_rational_update(f.model, config, *r.task, r.second);
      benchmark::DoNotOptimize(u.theta_next.data());
    }
}

void BM_Fast(benchmark::State& state, Method method) {
  const Fixture& f = fixture();
  const EstimatorConfig config = with_method(method);
  std::vector<UpdateAttempt> out(f.requests.size());
  for (auto _ : state) {
    estimate_rational_updates(f.model, config, f.requests.data(), f.requests.size(), out.data());
    benchmark::DoNotOptimize(out.data());
  }
  for (const UpdateAttempt& a : out)
    if (!a.update) state.SkipWithError("a request failed");
}

const std::vector<std::pair<std::string, Method>> kMethods = {{"ls", Method::kLeastSquares},
                                                              {"m1", Method::kMethod1},
                                                              {"m2", Method::kMethod2},
                                                              {"prop", Method::kProposed},
                                                              {"opt", Method::kOptimal}};

}  // namespace

int main(int argc, char** argv) {
  fixture();  // the tasks are simulated once, before any benchmark's timing
  for (const auto& [name, m] : kMethods) {
    benchmark::RegisterBenchmark(("BM_Reference_" + name).c_str(), BM_Reference, m)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_Fast_" + name).c_str(), BM_Fast, m)
        ->Unit(benchmark::kMillisecond);
  }
  const std::map<std::string, double> med = ffrig::bench::run_medians(argc, argv, 5);
  // The medians are in each benchmark's unit (ms).
  std::printf("\nmedians (CPU time) of %d requests of the two-mass stage, fast / reference:\n",
              kLanes);
  for (const auto& [name, m] : kMethods) {
    const std::string ref = "BM_Reference_" + name, fast = "BM_Fast_" + name;
    if (med.count(ref) && med.count(fast))
      std::printf("  %-5s reference %8.2f ms  fast %8.2f ms  ratio %.3f\n", name.c_str(),
                  med.at(ref), med.at(fast), med.at(fast) / med.at(ref));
  }
  benchmark::Shutdown();
  return 0;
}
