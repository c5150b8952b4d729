// step() and render() allocate nothing after construction: counted by replacing the global
// operator new for this test binary.
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "linux_side/sim/simulator.hpp"
#include "tests/support/alloc_counter.hpp"

REFLEX_TEST_COUNT_ALLOCATIONS();

using namespace reflex::sim;

TEST(SimAlloc, StepAndRenderDoNotAllocate) {
  auto sim = Simulator::load(REFLEX_SOURCE_DIR "/config/sim.yaml", 320, 240);
  ASSERT_TRUE(sim) << sim.error().message;
  std::vector<std::uint8_t> buf(sim->frame_bytes());
  // Warm up once, then count.
  sim->step(std::chrono::milliseconds(50));
  ASSERT_EQ(sim->render(CameraId::front, buf), RenderError::ok);
  const auto before = reflex::test::allocations();
  int visible = 0;
  for (int f = 0; f < 200; ++f) {
    sim->step(std::chrono::milliseconds(50));
    ASSERT_EQ(sim->render(CameraId::front, buf), RenderError::ok);
    ASSERT_EQ(sim->render(CameraId::omni, buf), RenderError::ok);
    visible += sim->truth().ball().in(CameraId::front).visible;
  }
  EXPECT_EQ(reflex::test::allocations() - before, 0);
  // The counter works: a vector allocates.
  {
    std::vector<int> v(10);
    EXPECT_GT(reflex::test::allocations() - before, 0);
  }
  EXPECT_GE(visible, 0);
}
