// Reads a logged task file and prints, as JSON, how many servo samples it holds, how many of
// them are marked late (servo_sample_t.late) and which (their k, in log order), so that the
// realtime tests can check what was logged against what the controller reported and against
// the late samples they caused. Also what a tick costs the loop while it catches up
// (scripts/bench_tick_cost.py): "catch_up_us", the median time between two consecutive late
// samples of a run of late ticks after its first two (those fire at once, one after the other's
// y; the first carries the stall), from the samples' utime; -1 without such runs.
//   servo_late_count TASK_FILE.lcmlog
#include <ffrig_lcm/servo_block_t.hpp>
#include <ffrig_lcm/servo_sample_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: servo_late_count TASK_FILE.lcmlog\n");
    return 2;
  }
  lcm::LogFile log(argv[1], "r");
  if (!log.good()) {
    std::fprintf(stderr, "servo_late_count: cannot read %s\n", argv[1]);
    return 1;
  }
  long samples = 0, late = 0, bad = 0;
  std::vector<long long> late_k;
  std::map<std::int64_t, std::int64_t> late_utime;  // k -> utime [us] of the late samples
  auto count = [&](const ffrig_lcm::servo_sample_t& s) {
    ++samples;
    if (s.late != 0) {
      ++late;
      late_utime[s.k] = s.utime;
      late_k.push_back(static_cast<long long>(s.k));
    }
  };
  // The logger's blocks (FFRIG_SERVO_BLK), or single samples (FFRIG_SERVO) of older files.
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == "FFRIG_SERVO_BLK") {
      ffrig_lcm::servo_block_t b{};
      if (b.decode(e->data, 0, static_cast<int>(e->datalen)) < 0 || b.n < 1 ||
          b.n > ffrig_lcm::servo_block_t::CAPACITY) {
        ++bad;
        continue;
      }
      for (std::int32_t i = 0; i < b.n; ++i) count(b.samples[i]);
    } else if (e->channel == "FFRIG_SERVO") {
      ffrig_lcm::servo_sample_t s{};
      if (s.decode(e->data, 0, static_cast<int>(e->datalen)) < 0) {
        ++bad;
        continue;
      }
      count(s);
    }
  }
  std::vector<std::int64_t> spacing;
  long run = 0;  // late samples so far in the run that ends at the previous k
  std::int64_t prev_k = -2, prev_utime = 0;
  for (const auto& [k, utime] : late_utime) {
    run = k == prev_k + 1 ? run + 1 : 1;
    if (run >= 3) spacing.push_back(utime - prev_utime);
    prev_k = k;
    prev_utime = utime;
  }
  long long catch_up_us = -1;
  if (!spacing.empty()) {
    std::nth_element(spacing.begin(), spacing.begin() + spacing.size() / 2, spacing.end());
    catch_up_us = static_cast<long long>(spacing[spacing.size() / 2]);
  }
  std::printf(
      "{\"servo_samples\": %ld, \"late\": %ld, \"undecodable\": %ld, \"catch_up_us\": %lld, "
      "\"late_k\": [",
      samples, late, bad, catch_up_us);
  for (std::size_t i = 0; i < late_k.size(); ++i) std::printf(i ? ", %lld" : "%lld", late_k[i]);
  std::printf("]}\n");
  return 0;
}
