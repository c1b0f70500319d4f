// Counts the bytes this test binary requests from the heap (malloc and friends, operator new
// included: controller/alloc_counter.cpp is linked in), so a test can prove that an oversized
// length field allocated nothing, whether C++ (operator new) or C (liblcm's malloc) would have.
#pragma once

#include <cstddef>
#include <functional>

namespace ffrig::rig::testing {

/// Bytes requested from the heap while `f` ran (on any thread of this binary).
std::size_t bytes_allocated_by(const std::function<void()>& f);

}  // namespace ffrig::rig::testing
