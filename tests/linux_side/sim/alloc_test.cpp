// step() and render() allocate nothing after construction: counted by replacing the global
// operator new for this test binary.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <vector>

#include "linux_side/sim/simulator.hpp"

namespace {
std::atomic<long> g_allocs{0};
}

// The replacements below pair malloc with free by design; with sanitizers g++ inlines them and
// cannot see that, hence:
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace reflex::sim;

TEST(SimAlloc, StepAndRenderDoNotAllocate) {
  auto sim = Simulator::load(REFLEX_SOURCE_DIR "/config/sim.yaml", 320, 240);
  ASSERT_TRUE(sim) << sim.error().message;
  std::vector<std::uint8_t> buf(sim->frame_bytes());
  // Warm up once, then count.
  sim->step(std::chrono::milliseconds(50));
  ASSERT_EQ(sim->render(CameraId::front, buf), RenderError::ok);
  const long before = g_allocs.load();
  int visible = 0;
  for (int f = 0; f < 200; ++f) {
    sim->step(std::chrono::milliseconds(50));
    ASSERT_EQ(sim->render(CameraId::front, buf), RenderError::ok);
    ASSERT_EQ(sim->render(CameraId::omni, buf), RenderError::ok);
    visible += sim->truth().ball().in(CameraId::front).visible;
  }
  EXPECT_EQ(g_allocs.load() - before, 0);
  // The counter works: a vector allocates.
  {
    std::vector<int> v(10);
    EXPECT_GT(g_allocs.load() - before, 0);
  }
  EXPECT_GE(visible, 0);
}
