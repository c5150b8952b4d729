// ShmEvent: wake-ups across fork() and threads, timeouts never early, no lost wake-up.
#include "shared/event.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "shared/shm_region.hpp"
#include "test_util.hpp"

using namespace reflex;
using namespace std::chrono_literals;

namespace {

struct Shared {
  ShmEvent ev;         // parent -> child
  ShmEvent back;       // child -> parent
  std::atomic<std::uint32_t> payload;
};

}  // namespace

TEST(ShmEvent, TimeoutReturnsTimedOutNotEarly) {
  ShmEvent ev;
  ev.init();
  const auto deadline = monotonic_now() + 20ms;
  EXPECT_EQ(ev.wait(ev.value(), deadline), WaitResult::timed_out);
  EXPECT_GE(monotonic_now(), deadline);
  EXPECT_EQ(ev.waiters(), 0u);
  // A deadline in the past: timed_out at once; an already moved counter: changed at once.
  EXPECT_EQ(ev.wait(ev.value(), monotonic_now() - 1s), WaitResult::timed_out);
  const auto before = ev.value();
  ev.signal();
  EXPECT_EQ(ev.wait(before, monotonic_now() + 10s), WaitResult::changed);
  EXPECT_EQ(ev.value(), before + 1);
}

TEST(ShmEvent, WakesAllThreadWaiters) {
  ShmEvent ev;
  ev.init();
  constexpr int kThreads = 4;
  std::atomic<int> changed{0};
  const auto seen = ev.value();
  std::vector<std::thread> ts;
  for (int i = 0; i < kThreads; ++i)
    ts.emplace_back([&] {
      if (ev.wait(seen, monotonic_now() + 30s) == WaitResult::changed) changed.fetch_add(1);
    });
  // Not a sleep: wait until every thread is inside wait() (or already returned — impossible here).
  while (ev.waiters() < kThreads) std::this_thread::yield();
  ev.signal();
  for (auto& t : ts) t.join();
  EXPECT_EQ(changed.load(), kThreads);
  EXPECT_EQ(ev.waiters(), 0u);
}

TEST(ShmEvent, NoLostWakeupPingPongThreads) {
  // Two threads hand a token back and forth 20000 times; a lost wake-up would hit the 30 s deadline.
  ShmEvent a, b;
  a.init();
  b.init();
  constexpr std::uint32_t kRounds = 20000;
  std::atomic<std::uint32_t> timeouts{0};
  std::thread t([&] {
    std::uint32_t seen = 0;
    for (std::uint32_t i = 0; i < kRounds; ++i) {
      if (a.wait(seen, monotonic_now() + 30s) == WaitResult::timed_out) timeouts.fetch_add(1);
      seen = a.value();
      b.signal();
    }
  });
  std::uint32_t seen = 0;
  for (std::uint32_t i = 0; i < kRounds; ++i) {
    a.signal();
    if (b.wait(seen, monotonic_now() + 30s) == WaitResult::timed_out) timeouts.fetch_add(1);
    seen = b.value();
  }
  t.join();
  EXPECT_EQ(timeouts.load(), 0u);
  EXPECT_EQ(a.value(), kRounds);
  EXPECT_EQ(b.value(), kRounds);
}

TEST(ShmEvent, WakesAcrossFork) {
  const auto name = test::shm_name("event");
  (void)shm::Region::unlink(name);
  auto region = shm::Region::create(name, "reflex.test.event", 1, sizeof(Shared));
  ASSERT_TRUE(region) << region.error().message;
  auto* s = new (region->payload()) Shared{};
  s->ev.init();
  s->back.init();

  // The child waits for the parent's signal, reads the payload the parent wrote before it, and
  // answers on `back`. Exit codes: 0 ok, 1 timed out, 2 payload not visible.
  const auto seen = s->ev.value();
  const pid_t child = test::fork_child([s, seen] {
    if (s->ev.wait(seen, monotonic_now() + 30s) != WaitResult::changed) return 1;
    if (s->payload.load(std::memory_order_relaxed) != 42u) return 2;
    s->back.signal();
    return 0;
  });
  ASSERT_GT(child, 0);
  while (s->ev.waiters() == 0) std::this_thread::yield();  // child is inside wait()
  const auto back_seen = s->back.value();
  s->payload.store(42, std::memory_order_relaxed);
  s->ev.signal();
  EXPECT_EQ(s->back.wait(back_seen, monotonic_now() + 30s), WaitResult::changed);
  EXPECT_EQ(test::wait_child(child), 0);

  // And a child that never signals: the parent times out.
  const auto seen2 = s->back.value();
  const pid_t quiet = test::fork_child([] { return 0; });
  EXPECT_EQ(s->back.wait(seen2, monotonic_now() + 50ms), WaitResult::timed_out);
  EXPECT_EQ(test::wait_child(quiet), 0);
  (void)shm::Region::unlink(name);
}
