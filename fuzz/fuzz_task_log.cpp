// Fuzz target: the task-log reader (ffrig-tuner --log/--watch, ffrig-status, ffrig-report) on
// arbitrary file bytes. Any outcome but a TaskData or a named Error is a bug: a crash, a
// sanitizer report, or an allocation over libFuzzer's -malloc_limit_mb.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ffrig/rig/task_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ffrig::RigConfig config = ffrig::paper_setup();
  const std::vector<std::uint8_t> bytes(data, data + size);
  try {
    ffrig::rig::task_from_log_bytes(bytes, "fuzz.lcmlog", config, ffrig::rig::MessageBounds{});
  } catch (const ffrig::Error&) {
  }
  return 0;
}
