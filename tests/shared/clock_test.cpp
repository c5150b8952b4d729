#include "shared/clock.hpp"

#include <gtest/gtest.h>
#include <time.h>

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
