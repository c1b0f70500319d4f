// Reads a logged task file and prints, as JSON, how many servo samples it holds and how many of
// them are marked late (servo_sample_t.late), so that the realtime tests can check what was
// logged against what the controller reported.
//   servo_late_count TASK_FILE.lcmlog
#include <ffrig_lcm/servo_sample_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <cstring>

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
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != "FFRIG_SERVO") continue;
    ffrig_lcm::servo_sample_t s;
    if (s.decode(e->data, 0, static_cast<int>(e->datalen)) < 0) {
      ++bad;
      continue;
    }
    ++samples;
    late += s.late != 0;
  }
  std::printf("{\"servo_samples\": %ld, \"late\": %ld, \"undecodable\": %ld}\n", samples, late,
              bad);
  return 0;
}
