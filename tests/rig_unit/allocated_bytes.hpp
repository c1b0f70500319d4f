// Counts the bytes this test binary allocates with operator new (replaced globally in
// allocated_bytes.cpp), so a test can prove that an oversized length field allocated nothing.
#pragma once

#include <cstddef>
#include <functional>

namespace ffrig::rig::testing {

/// Bytes requested from operator new while `f` ran (on any thread of this binary).
std::size_t bytes_allocated_by(const std::function<void()>& f);

}  // namespace ffrig::rig::testing
