// The plant's fault points for tests ([plant_sim] stall_at, lose_u_at, lose_y_at, stall_ms, in
// the tasks of fault_tasks; settings.hpp), shared by the one-axis and the multi-axis plant so
// that the same keys mean the same thing in both. Sorted once; each query is a binary search,
// allocation-free per message.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include "ffrig/rig/settings.hpp"

namespace ffrig::rig {

class PlantFaults {
 public:
  explicit PlantFaults(const PlantSimSettings& s)
      : stall_at_(sorted(s.stall_at)),
        lose_u_at_(sorted(s.lose_u_at)),
        lose_y_at_(sorted(s.lose_y_at)),
        tasks_(sorted(s.fault_tasks)),
        stall_(std::chrono::microseconds(static_cast<std::int64_t>(s.stall_ms * 1000.0))) {}

  /// The first send of u(k) of `task` is lost (not stepped, not answered).
  bool lose_u(std::int64_t task, std::int64_t k) const { return at(lose_u_at_, task, k); }
  /// The first answer to u(k) of `task` is delayed by stall().
  bool stall(std::int64_t task, std::int64_t k) const { return at(stall_at_, task, k); }
  /// The first y(k) of `task` is computed but not sent.
  bool lose_y(std::int64_t task, std::int64_t k) const { return at(lose_y_at_, task, k); }
  std::chrono::microseconds stall_time() const { return stall_; }
  bool any() const { return !stall_at_.empty() || !lose_u_at_.empty() || !lose_y_at_.empty(); }

 private:
  static std::vector<std::int64_t> sorted(std::vector<std::int64_t> v) {
    std::sort(v.begin(), v.end());
    return v;
  }
  static bool listed(const std::vector<std::int64_t>& v, std::int64_t x) {
    return std::binary_search(v.begin(), v.end(), x);
  }
  bool at(const std::vector<std::int64_t>& ks, std::int64_t task, std::int64_t k) const {
    return listed(ks, k) && (tasks_.empty() || listed(tasks_, task));
  }

  std::vector<std::int64_t> stall_at_, lose_u_at_, lose_y_at_, tasks_;
  std::chrono::microseconds stall_;
};

}  // namespace ffrig::rig
