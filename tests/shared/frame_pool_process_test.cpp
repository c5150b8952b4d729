// FramePool across processes (fork): reader processes never see a slot rewritten while attached
// (N = R + 2, the writer never fails), and a reader killed with SIGKILL while attached — or whose
// pid was reused — is reclaimed by reclaim_dead_readers() and its slot becomes free again.
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include "shared/event.hpp"
#include "shared/frame_pool.hpp"
#include "test_util.hpp"

using namespace reflex;
using namespace std::chrono_literals;

namespace {

constexpr std::uint32_t kReaders = 3;

// Control block in anonymous shared memory (survives fork, no name to clean up).
struct Control {
  std::atomic<bool> done;
  std::atomic<std::uint64_t> seen[kReaders];
  std::atomic<std::uint64_t> torn;
  ShmEvent attached;
};

Control* map_control() {
  void* p = ::mmap(nullptr, sizeof(Control), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return nullptr;
  return new (p) Control{};
}

void fill(std::span<std::uint8_t> d, std::uint64_t seq) {
  for (std::size_t i = 0; i + 8 <= d.size(); i += 8) std::memcpy(d.data() + i, &seq, 8);
}
bool intact(const FrameRef& f) {
  for (std::size_t i = 0; i + 8 <= f.bytes; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, f.data + i, 8);
    if (w != f.sequence) return false;
  }
  return true;
}

bool publish_one(FramePool& pool) {
  auto s = pool.try_acquire();
  if (!s) return false;
  fill(s->data, pool.newest_sequence() + 1);
  FrameInfo info;
  info.bytes_used = static_cast<std::uint32_t>(s->data.size());
  return pool.publish(s->index, info).has_value();
}

// Kills and reaps a child if a test assertion returns early, so no child outlives the test.
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() {
    if (pid > 0 && ::kill(pid, SIGKILL) == 0) ::waitpid(pid, nullptr, 0);
  }
};

struct PoolGuard {
  std::string name;
  ~PoolGuard() { (void)shm::Region::unlink(name); }
};

}  // namespace

TEST(FramePoolProcess, ReadersNeverSeeARewrittenSlotAndWriterNeverFails) {
  PoolGuard g{test::shm_name("fpp-stress")};
  (void)shm::Region::unlink(g.name);
  auto pool = FramePool::create(g.name, FramePoolConfig{kReaders + 2, kReaders, 32, 16, 64, 0x56595559, 0});
  ASSERT_TRUE(pool) << pool.error().message;
  ASSERT_TRUE(pool->become_writer());
  Control* c = map_control();
  ASSERT_NE(c, nullptr);
  struct Unmap {
    Control* c;
    ~Unmap() { ::munmap(c, sizeof(Control)); }
  } unmap{c};

  pid_t kids[kReaders];
  for (std::uint32_t k = 0; k < kReaders; ++k) {
    kids[k] = test::fork_child([&, k] {
      // Each reader process opens the pool by name, like a tracker would.
      auto mine = FramePool::open(g.name);
      if (!mine) return 10;
      auto id = mine->register_reader();
      if (!id) return 11;
      std::uint64_t last = 0;
      while (!c->done.load(std::memory_order_acquire)) {
        auto f = mine->attach_newest(*id, last + 1);
        if (!f) { ::sched_yield(); continue; }
        if (!intact(*f)) c->torn.fetch_add(1);
        ::sched_yield();  // hold the slot while the writer keeps publishing
        if (!intact(*f)) c->torn.fetch_add(1);
        last = f->sequence;
        c->seen[k].fetch_add(1, std::memory_order_relaxed);
        (void)mine->detach(*id);
      }
      return mine->unregister_reader(*id) ? 0 : 12;
    });
    ASSERT_GT(kids[k], 0);
  }
  struct StopKids {
    Control* c;
    ~StopKids() { c->done.store(true, std::memory_order_release); }
  } stop{c};
  // Publish until every reader has verified many frames (a count, not a time), with a cap so a
  // dead child cannot hang the test.
  constexpr std::uint64_t kMinFrames = 20000, kMinSeenEach = 300, kCap = 3'000'000;
  std::uint64_t failures = 0, published = 0;
  auto min_seen = [&] {
    std::uint64_t m = ~0ull;
    for (auto& s : c->seen) m = std::min<std::uint64_t>(m, s.load(std::memory_order_relaxed));
    return m;
  };
  while (published < kCap && (published < kMinFrames || min_seen() < kMinSeenEach)) {
    if (publish_one(*pool)) ++published; else ++failures;
    if (published % 32 == 0) ::sched_yield();
  }
  c->done.store(true, std::memory_order_release);
  for (auto kid : kids) EXPECT_EQ(test::wait_child(kid), 0);
  EXPECT_EQ(failures, 0u);
  EXPECT_EQ(pool->stats().acquire_failures, 0u);
  EXPECT_EQ(c->torn.load(), 0u);
  EXPECT_GE(min_seen(), kMinSeenEach);
  EXPECT_TRUE(pool->stats().readers.empty());
}

TEST(FramePoolProcess, ReaderKilledWhileAttachedIsReclaimed) {
  PoolGuard g{test::shm_name("fpp-kill")};
  (void)shm::Region::unlink(g.name);
  // N = 2, R = 1: while the dead reader pins one slot and the other is newest, the writer is stuck;
  // after reclaim it gets the pinned slot back.
  auto pool = FramePool::create(g.name, FramePoolConfig{2, 1, 32, 16, 64, 0x56595559, 0});
  ASSERT_TRUE(pool) << pool.error().message;
  ASSERT_TRUE(pool->become_writer());
  ASSERT_TRUE(publish_one(*pool));
  Control* c = map_control();
  ASSERT_NE(c, nullptr);
  struct Unmap {
    Control* c;
    ~Unmap() { ::munmap(c, sizeof(Control)); }
  } unmap{c};
  const auto seen = c->attached.value();
  const pid_t child = test::fork_child([&] {
    auto id = pool->register_reader();
    if (!id) return 1;
    if (!pool->attach_newest(*id)) return 2;
    c->attached.signal();
    for (;;) ::pause();  // attached until SIGKILL
  });
  ASSERT_GT(child, 0);
  ChildGuard guard{child};
  ASSERT_EQ(c->attached.wait(seen, Clock::now() + 30s), WaitResult::changed);
  auto st = pool->stats();
  ASSERT_EQ(st.readers.size(), 1u);
  EXPECT_EQ(st.readers[0].pid, child);
  const auto pinned = st.readers[0].attached_slot;
  ASSERT_GE(pinned, 0);
  EXPECT_EQ(st.slots[static_cast<std::size_t>(pinned)].refcount, 1u);
  EXPECT_EQ(pool->reclaim_dead_readers(), 0u);  // alive: untouched

  ASSERT_TRUE(publish_one(*pool));  // into the other slot
  EXPECT_EQ(pool->try_acquire().error(), PoolError::no_free_slot);

  ASSERT_EQ(::kill(child, SIGKILL), 0);
  // Wait for its death but leave it a zombie: a supervisor may reclaim before reaping.
  siginfo_t si{};
  ASSERT_EQ(::waitid(P_PID, static_cast<id_t>(child), &si, WEXITED | WNOWAIT), 0);
  EXPECT_EQ(pool->reclaim_dead_readers(), 1u);
  st = pool->stats();
  EXPECT_TRUE(st.readers.empty());
  EXPECT_EQ(st.slots[static_cast<std::size_t>(pinned)].refcount, 0u);
  auto s = pool->try_acquire();
  ASSERT_TRUE(s);
  EXPECT_EQ(static_cast<std::int32_t>(s->index), pinned);
  EXPECT_EQ(test::wait_child(child), 128 + SIGKILL);
  guard.pid = -1;
  EXPECT_EQ(pool->reclaim_dead_readers(), 0u);
  // The freed entry can be registered again.
  EXPECT_TRUE(pool->register_reader());
}

TEST(FramePoolProcess, ReusedPidIsReclaimed) {
  PoolGuard g{test::shm_name("fpp-reuse")};
  (void)shm::Region::unlink(g.name);
  auto pool = FramePool::create(g.name, FramePoolConfig{3, 1, 32, 16, 64, 0x56595559, 0});
  ASSERT_TRUE(pool) << pool.error().message;
  ASSERT_TRUE(pool->become_writer());
  ASSERT_TRUE(publish_one(*pool));
  auto id = pool->register_reader();
  ASSERT_TRUE(id);
  ASSERT_TRUE(pool->attach_newest(*id));
  // Pretend our pid belonged to another, earlier process: the recorded starttime differs.
  auto* base = static_cast<std::uint8_t*>(pool->region().payload());
  auto* hdr = reinterpret_cast<FramePoolHeader*>(base);
  auto* entry = reinterpret_cast<FrameReaderEntry*>(base + hdr->readers_offset) + *id;
  entry->starttime.store(entry->starttime.load() + 12345);
  EXPECT_EQ(pool->reclaim_dead_readers(), 1u);
  EXPECT_TRUE(pool->stats().readers.empty());
  for (const auto& s : pool->stats().slots) EXPECT_EQ(s.refcount, 0u);
}
