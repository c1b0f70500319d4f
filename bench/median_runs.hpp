// Runs the registered Google benchmarks `repetitions` times each and returns each one's median
// CPU time [ns] by function name, so that a bench can print ratios against its baseline run in
// the same invocation. CPU, not wall: on a shared machine the wall time also counts the other
// processes' turns.
#pragma once

#include <benchmark/benchmark.h>

#include <map>
#include <string>
#include <vector>

namespace ffrig::bench {

class MedianReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> median_ns;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.aggregate_name == "median")
        median_ns[r.run_name.function_name] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
};

/// Google Benchmark's main with `--benchmark_repetitions=N --benchmark_report_aggregates_only`
/// put before the user's own arguments (which may override them).
inline std::map<std::string, double> run_medians(int argc, char** argv, int repetitions) {
  std::vector<char*> args(argv, argv + argc);
  std::string reps = "--benchmark_repetitions=" + std::to_string(repetitions);
  std::string only = "--benchmark_report_aggregates_only=true";
  args.insert(args.begin() + 1, {reps.data(), only.data()});
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  MedianReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  return reporter.median_ns;
}

}  // namespace ffrig::bench
