#include "allocated_bytes.hpp"

#include "alloc_counter.hpp"

namespace ffrig::rig::testing {

std::size_t bytes_allocated_by(const std::function<void()>& f) {
  const std::size_t before = heap_bytes_requested();
  f();
  return heap_bytes_requested() - before;
}

}  // namespace ffrig::rig::testing
