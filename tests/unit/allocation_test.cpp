// Proves that the control loop allocates nothing: malloc and friends are interposed in this
// test binary and counted while a flag is set (Eigen and operator new both end in malloc).
#include <dlfcn.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "ffrig/closed_loop.hpp"
#include "ffrig/rig_config.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
extern "C" void* __libc_memalign(std::size_t, std::size_t);

namespace {
std::atomic<long> g_allocations{0};
thread_local bool g_counting = false;
inline void count() {
  if (g_counting) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  count();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  count();
  return __libc_memalign(a, n);
}
int posix_memalign(void** out, std::size_t a, std::size_t n) {
  count();
  *out = __libc_memalign(a, n);
  return *out ? 0 : 12;
}
}

namespace ffrig {
namespace {

class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

TEST(Allocation, TheCounterSeesAllocations) {
  // The check below must be able to fail: an allocation in the window is counted.
  CountAllocations counter;
  std::vector<double>* v = new std::vector<double>(100);
  const long seen = counter.count();
  delete v;
  EXPECT_GE(seen, 2);
}

TEST(Allocation, ControllerAndPlantAllocateNothingPerTaskOrSample) {
  const RigConfig c = paper_setup();
  FeedbackFeedforwardController controller(c.feedback, c.basis, reference_signal(c));
  PlantEmulator plant(true_plant(c), c.noise, c.feedback, c.seed);
  const Eigen::VectorXd theta_next = c.theta0;
  double sink = 0.0;
  long allocations = 0;
  {
    CountAllocations counter;
    for (int task = 0; task < 2; ++task) {
      controller.begin_task(task == 0 ? c.theta_init : theta_next);
      plant.begin_task(static_cast<std::uint64_t>(task));
      while (!controller.task_done()) {
        const double u = controller.control();
        controller.measure(plant.respond(u));
        sink += controller.last().e;
      }
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace ffrig
