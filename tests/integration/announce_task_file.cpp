// A forged logger for the tuner's confinement test: announces a task file on FFRIG_TASK_FILE as
// an attacker on the bus would, with the file's correct FNV-1a checksum if it can read it.
//   announce_task_file URL TASK PATH [--example]   --example first writes a task file built
//                                                  like the logger's (the paper's config) to PATH
#include <ffrig_lcm/task_file_t.hpp>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "example_task.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"
#include "ffrig/rig/fnv1a.hpp"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: announce_task_file URL TASK PATH [--example]\n");
    return 2;
  }
  const std::string path = argv[3];
  if (argc > 4 && std::string(argv[4]) == "--example")
    ffrig::rig::testing::write_task_file(
        path, ffrig::rig::testing::example_task(ffrig::paper_setup(), std::stol(argv[2])));
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) return 3;
  ffrig_lcm::task_file_t a{};
  a.utime = ffrig::rig::utime_now();
  a.task = std::stol(argv[2]);
  a.path = path;
  a.index = path + ".json";
  a.complete = 1;
  // /dev/zero and FIFOs have no checksum to compute: a made-up one.
  const bool special = path.rfind("/dev/", 0) == 0 || path.find("fifo") != std::string::npos;
  a.checksum = special ? "0000000000000000" : ffrig::rig::file_fnv1a64(path);
  lcm.publish(ffrig::rig::channel::kTaskFile, &a);
  std::printf("announced %s (checksum %s)\n", path.c_str(), a.checksum.c_str());
  return 0;
}
