#include "shared/clock.hpp"

#include <gtest/gtest.h>
#include <time.h>

#include <atomic>
#include <thread>

using namespace reflex;
using namespace std::chrono_literals;

TEST(Clock, AgreesWithMonotonicAndIsMonotone) {
  Clock::init();
  auto a = Clock::now();
  auto m = monotonic_now();
  auto b = Clock::now();
  EXPECT_LE(a, b);
  // Same epoch as CLOCK_MONOTONIC: within a generous 50 ms even on a noisy VM (calibration drift
  // is ppm-level; this checks the epoch, not the precision).
  EXPECT_LT(std::chrono::abs(m - a), 50ms);
  TimePoint prev = Clock::now();
  for (int i = 0; i < 100000; ++i) {
    auto t = Clock::now();
    ASSERT_GE(t, prev);
    prev = t;
  }
}

TEST(Clock, TicksRoundTrip) {
  const auto d = 12345678ns;
  const auto ticks = Tsc::from_duration(d);
  EXPECT_NEAR(static_cast<double>(Tsc::to_duration(ticks).count()), 12345678.0, 2.0);
  EXPECT_FALSE(Clock::describe().empty());
}

TEST(Clock, ResyncKeepsClockMonotoneAndNearMonotonic) {
  Clock::init();
  // Resync repeatedly while another thread reads: readers must never see time go backwards, and
  // after resyncs the offset to CLOCK_MONOTONIC is bounded by the last measured correction.
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> backwards{0};
  std::thread reader([&] {
    TimePoint prev = Clock::now();
    while (!stop.load(std::memory_order_relaxed)) {
      const TimePoint t = Clock::now();
      if (t < prev) backwards.fetch_add(1, std::memory_order_relaxed);
      prev = t;
    }
  });
  for (int i = 0; i < 5; ++i) {
    Clock::resync();
    std::this_thread::sleep_for(210ms);  // pacing only (resync is rate-limited to 5 Hz), not synchronisation
  }
  stop.store(true);
  reader.join();
  EXPECT_EQ(backwards.load(), 0u);
  EXPECT_LT(std::chrono::abs(Clock::offset_from_monotonic()), 50ms);
}
