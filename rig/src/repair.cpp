#include "ffrig/rig/repair.hpp"
#include "ffrig/rig/channels.hpp"
#include "ffrig/rig/clocks.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace ffrig::rig {

ffrig_lcm::repair_request_t make_repair_request(std::int64_t task,
                                                const std::vector<std::pair<long, long>>& missing,
                                                bool need_start) {
  ffrig_lcm::repair_request_t m{};
  m.utime = utime_now();
  m.task = task;
  m.need_start = need_start ? 1 : 0;
  const std::size_t n = std::min<std::size_t>(missing.size(), channel::kMaxRepairRanges);
  m.n_ranges = static_cast<std::int32_t>(n);
  for (std::size_t i = 0; i < n; ++i) {
    m.first.push_back(missing[i].first);
    m.last.push_back(missing[i].second);
  }
  return m;
}

std::string decode_repair_request(const void* data, std::size_t size,
                                  ffrig_lcm::repair_request_t& out) {
  // Layout: 8-byte type hash, utime, task (int64), need_start (int8), n_ranges (int32, big
  // endian). LCM's decoder resizes the arrays to n_ranges before it checks the buffer.
  constexpr std::size_t kCountAt = 8 + 8 + 8 + 1;
  if (size < kCountAt + 4) return fmt::format("{} bytes: too short for repair_request_t", size);
  const auto* p = static_cast<const std::uint8_t*>(data) + kCountAt;
  const auto n =
      static_cast<std::int32_t>((std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) |
                                (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]});
  if (n < 0 || n > channel::kMaxRepairRanges)
    return fmt::format("n_ranges = {} outside 0..{}", n, channel::kMaxRepairRanges);
  if (out.decode(data, 0, static_cast<int>(size)) < 0) return "does not decode as repair_request_t";
  for (std::int32_t i = 0; i < n; ++i)
    if (out.first[static_cast<std::size_t>(i)] > out.last[static_cast<std::size_t>(i)])
      return fmt::format("range {}: first {} > last {}", i, out.first[static_cast<std::size_t>(i)],
                         out.last[static_cast<std::size_t>(i)]);
  return "";
}

}  // namespace ffrig::rig
