// The [rt-safe] calls of shared/ never allocate: this binary replaces global operator new with a
// counting one and runs each hot path many times between two reads of the counter.
#include <gtest/gtest.h>

#include <array>

#include "shared/event.hpp"
#include "shared/frame_pool.hpp"
#include "shared/latest_cell.hpp"
#include "shared/spsc_ring.hpp"
#include "shared/stats.hpp"
#include "test_util.hpp"
#include "tests/support/alloc_counter.hpp"

REFLEX_TEST_COUNT_ALLOCATIONS();

using namespace reflex;
using namespace std::chrono_literals;

TEST(NoAllocation, HotPathsOfSharedPrimitives) {
  // Init (may allocate).
  const auto name = test::shm_name("noalloc");
  (void)shm::Region::unlink(name);
  auto pool = FramePool::create(name, FramePoolConfig{4, 2, 32, 16, 64, 0x56595559, 0});
  ASSERT_TRUE(pool) << pool.error().message;
  ASSERT_TRUE(pool->become_writer());
  auto reader = pool->register_reader();
  ASSERT_TRUE(reader);
  alignas(64) static std::byte ring_mem[SpscRing<std::uint64_t>::bytes_for(64)];
  auto ring = SpscRing<std::uint64_t>::create(ring_mem, sizeof ring_mem, 64);
  ASSERT_TRUE(ring);
  LocalLatestCell<std::array<std::uint64_t, 8>> cell;
  ShmEvent ev;
  ev.init();
  OnlineStats stats;
  Histogram hist(0ms, 1ms, 100);
  Clock::init();

  const auto before = test::allocations();
  std::uint64_t sink = 0;
  for (int i = 0; i < 1000; ++i) {
    auto s = pool->try_acquire();
    ASSERT_TRUE(s);
    s->data[0] = static_cast<std::uint8_t>(i);
    FrameInfo info;
    info.capture_time = Clock::now();
    info.bytes_used = static_cast<std::uint32_t>(s->data.size());
    ASSERT_TRUE(pool->publish(s->index, info));
    auto f = pool->attach_newest(*reader);
    ASSERT_TRUE(f);
    sink += f->data[0];
    ASSERT_TRUE(pool->detach(*reader));

    ASSERT_TRUE(ring->try_push(static_cast<std::uint64_t>(i)));
    std::uint64_t v = 0;
    ASSERT_TRUE(ring->try_pop(v));
    sink += v;

    cell.cell().write(std::array<std::uint64_t, 8>{static_cast<std::uint64_t>(i)});
    sink += cell.cell().read()[0];

    ev.signal();
    (void)ev.wait(ev.value() - 1, Clock::now());  // counter moved: returns at once
    stats.add(Duration(i));
    hist.add(Duration(i) * 1000);
    sink += static_cast<std::uint64_t>(hist.percentile(0.5).count());
  }
  const auto after = test::allocations();
  EXPECT_EQ(after - before, 0u) << "allocations on rt-safe paths";
  EXPECT_NE(sink, 0u);
  // The counter works (so a zero above means something).
  auto* p = new int(5);
  EXPECT_EQ(test::allocations(), after + 1);
  delete p;
  (void)shm::Region::unlink(name);
}
