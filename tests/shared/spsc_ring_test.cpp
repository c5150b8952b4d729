// SpscRing: creation checks, full/empty behaviour, and fuzz — two threads pass 10M sequence
// numbers (order and completeness checked), and two processes over a shm region (fork).
#include "shared/spsc_ring.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <thread>

#include "shared/shm_region.hpp"
#include "test_util.hpp"

using namespace reflex;

namespace {

#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr std::uint64_t kFuzzCount = 1'000'000;  // sanitizers run ~10x slower; same code paths
#else
constexpr std::uint64_t kFuzzCount = 10'000'000;
#endif

struct Aligned {
  void* p;
  explicit Aligned(std::size_t n) : p(std::aligned_alloc(64, (n + 63) / 64 * 64)) {}
  ~Aligned() { std::free(p); }
};

struct Msg {
  std::uint64_t seq;
  std::uint64_t check;  // ~seq, so a torn element is caught too
};

}  // namespace

TEST(SpscRing, CreateChecksArguments) {
  Aligned m(SpscRing<int>::bytes_for(8) + 64);
  EXPECT_EQ(SpscRing<int>::create(m.p, SpscRing<int>::bytes_for(8), 6).error(), RingError::bad_capacity);
  EXPECT_EQ(SpscRing<int>::create(m.p, SpscRing<int>::bytes_for(8), 1).error(), RingError::bad_capacity);
  EXPECT_EQ(SpscRing<int>::create(m.p, SpscRing<int>::bytes_for(8) - 1, 8).error(), RingError::too_small);
  EXPECT_EQ(SpscRing<int>::create(static_cast<char*>(m.p) + 8, SpscRing<int>::bytes_for(8), 8).error(),
            RingError::bad_alignment);
  ASSERT_TRUE(SpscRing<int>::create(m.p, SpscRing<int>::bytes_for(8), 8));
  EXPECT_EQ(SpscRing<long>::attach(m.p, SpscRing<int>::bytes_for(8)).error(), RingError::elem_size_mismatch);
  EXPECT_TRUE(SpscRing<int>::attach(m.p, SpscRing<int>::bytes_for(8)));
}

TEST(SpscRing, FullEmptyAndFifo) {
  Aligned m(SpscRing<int>::bytes_for(4));
  auto prod = SpscRing<int>::create(m.p, SpscRing<int>::bytes_for(4), 4);
  ASSERT_TRUE(prod);
  auto cons = SpscRing<int>::attach(m.p, SpscRing<int>::bytes_for(4));
  ASSERT_TRUE(cons);
  int v = 0;
  EXPECT_FALSE(cons->try_pop(v));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(prod->try_push(i));
  EXPECT_FALSE(prod->try_push(99));
  EXPECT_EQ(prod->size_approx(), 4u);
  for (int round = 0; round < 10; ++round) {  // wrap around many times
    ASSERT_TRUE(cons->try_pop(v));
    EXPECT_EQ(v, round);
    ASSERT_TRUE(prod->try_push(round + 4));
    EXPECT_FALSE(prod->try_push(-1));
  }
  for (int i = 10; i < 14; ++i) {
    ASSERT_TRUE(cons->try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(cons->try_pop(v));
  EXPECT_TRUE(cons->empty_approx());
}

TEST(SpscRingFuzz, TwoThreadsPassEverySequenceNumberInOrder) {
  constexpr std::size_t kCap = 1024;
  Aligned m(SpscRing<Msg>::bytes_for(kCap));
  auto prod = SpscRing<Msg>::create(m.p, SpscRing<Msg>::bytes_for(kCap), kCap);
  ASSERT_TRUE(prod);
  auto cons = SpscRing<Msg>::attach(m.p, SpscRing<Msg>::bytes_for(kCap));
  ASSERT_TRUE(cons);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kFuzzCount; ++i) {
      while (!prod->try_push(Msg{i, ~i})) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0, errors = 0;
  Msg msg{};
  while (expected < kFuzzCount) {
    if (!cons->try_pop(msg)) {
      std::this_thread::yield();
      continue;
    }
    if (msg.seq != expected || msg.check != ~expected) ++errors;
    expected = msg.seq + 1;
  }
  producer.join();
  EXPECT_EQ(errors, 0u);
  EXPECT_EQ(expected, kFuzzCount);
  EXPECT_FALSE(cons->try_pop(msg));  // nothing extra
}

TEST(SpscRingFuzz, TwoProcessesOverShm) {
  constexpr std::size_t kCap = 256;
  constexpr std::uint64_t kCount = kFuzzCount / 10;
  const auto name = test::shm_name("ring");
  (void)shm::Region::unlink(name);
  auto region = shm::Region::create(name, "reflex.test.ring", kSpscLayoutVersion, SpscRing<Msg>::bytes_for(kCap));
  ASSERT_TRUE(region) << region.error().message;
  ASSERT_TRUE(SpscRing<Msg>::create(region->payload(), region->payload_size(), kCap));
  // The child opens the region by name, like a second program would, and produces.
  const pid_t child = test::fork_child([&] {
    auto r = shm::Region::open(name, "reflex.test.ring", kSpscLayoutVersion, SpscRing<Msg>::bytes_for(kCap));
    if (!r) return 1;
    auto p = SpscRing<Msg>::attach(r->payload(), r->payload_size());
    if (!p) return 2;
    for (std::uint64_t i = 0; i < kCount; ++i)
      while (!p->try_push(Msg{i, ~i})) ::sched_yield();
    return 0;
  });
  ASSERT_GT(child, 0);
  auto cons = SpscRing<Msg>::attach(region->payload(), region->payload_size());
  ASSERT_TRUE(cons);
  std::uint64_t expected = 0, errors = 0;
  Msg msg{};
  while (expected < kCount) {
    if (!cons->try_pop(msg)) {
      ::sched_yield();
      continue;
    }
    if (msg.seq != expected || msg.check != ~expected) ++errors;
    expected = msg.seq + 1;
  }
  EXPECT_EQ(test::wait_child(child), 0);
  EXPECT_EQ(errors, 0u);
  EXPECT_FALSE(cons->try_pop(msg));
  (void)shm::Region::unlink(name);
}
