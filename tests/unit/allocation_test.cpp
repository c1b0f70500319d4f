// Proves that the control loop allocates nothing: the heap calls of this thread are counted
// with the controller's own counter (controller/alloc_counter.cpp, linked into this binary: malloc
// and friends interposed, or the sanitizer's hooks), which sees Eigen, operator new and C code.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "ffrig/closed_loop.hpp"
#include "ffrig/rig_config.hpp"

namespace ffrig {
namespace {

/// Counts this thread's heap calls for its lifetime.
class CountAllocations {
 public:
  CountAllocations() { rig::begin_counting_allocations(); }
  ~CountAllocations() { stop(); }
  long stop() {
    if (!stopped_) calls_ = rig::end_counting_allocations();
    stopped_ = true;
    return calls_;
  }

 private:
  bool stopped_ = false;
  long calls_ = 0;
};

// The checks below must be able to fail: each kind of heap call in the window is counted, one
// call each. The pointers escape through volatile variables, so that the compiler may not drop
// an allocation it can see is freed again.
std::vector<double>* volatile g_vector;
void* volatile g_block;

TEST(Allocation, TheCounterSeesOperatorNewAndDelete) {
  CountAllocations counter;
  g_vector = new std::vector<double>(100);  // the vector and its storage
  delete g_vector;                          // both freed
  EXPECT_EQ(counter.stop(), 4);
}

TEST(Allocation, TheCounterSeesCAllocations) {
  CountAllocations counter;
  g_block = std::malloc(32);
  std::free(g_block);
  g_block = std::calloc(4, 8);
  std::free(g_block);
  g_block = std::realloc(nullptr, 64);  // a fresh block (a resize may count as two under ASan)
  std::free(g_block);
  g_block = strdup("glibc allocates inside itself");
  std::free(g_block);
  std::free(nullptr);  // not a heap call
  EXPECT_EQ(counter.stop(), 8);
}

TEST(Allocation, TheCounterSeesAlignedAllocations) {
  if (rig::counter_misses_aligned_allocations())
    GTEST_SKIP() << "TSan's malloc hook is not called for aligned allocations (alloc_counter.hpp)";
  CountAllocations counter;
  void* aligned = nullptr;
  ASSERT_EQ(posix_memalign(&aligned, 64, 128), 0);
  std::free(aligned);
  g_block = aligned_alloc(64, 128);
  std::free(g_block);
  EXPECT_EQ(counter.stop(), 4);
}

TEST(Allocation, TheCounterCountsThisThreadOnly) {
  // A thread that allocates costs this thread what an empty thread costs (std::thread's own
  // state), no more: the other thread's malloc and free are not in this thread's count. A first
  // thread beforehand, so that both measured ones reuse glibc's cached thread stack.
  std::thread([] {}).join();
  CountAllocations empty;
  std::thread([] {}).join();
  const long empty_thread = empty.stop();
  CountAllocations busy;
  std::thread([] { std::free(g_block = std::malloc(16)); }).join();
  EXPECT_EQ(busy.stop(), empty_thread);
  EXPECT_GT(empty_thread, 0);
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
    allocations = counter.stop();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace ffrig
