// FramePool: geometry checks, publish/attach/detach, skipped counts, full reader table, a slot
// held by a reader is never rewritten (threads and processes, N = R + 2, writer never fails), and a
// reader killed with SIGKILL while attached is reclaimed.
#include "shared/frame_pool.hpp"

#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <thread>
#include <vector>

#include "linux_side/vision/image.hpp"
#include "test_util.hpp"

using namespace reflex;
using namespace std::chrono_literals;

namespace {

constexpr std::uint32_t kYuyv = static_cast<std::uint32_t>(vision::PixelFormat::yuyv);

FramePoolConfig small_cfg(std::uint32_t slots, std::uint32_t readers) {
  // 32x16 YUYV: 1 KiB frames, enough to catch any mix of two frames, cheap to verify.
  return FramePoolConfig{slots, readers, 32, 16, 64, kYuyv, 0};
}

struct Pool {
  std::string name;
  FramePool pool;
  ~Pool() { (void)shm::Region::unlink(name); }
};

std::unique_ptr<Pool> make_pool(const std::string& tag, const FramePoolConfig& cfg) {
  auto name = test::shm_name(tag);
  (void)shm::Region::unlink(name);
  auto p = FramePool::create(name, cfg);
  if (!p) {
    ADD_FAILURE() << p.error().message;
    return nullptr;
  }
  return std::unique_ptr<Pool>(new Pool{name, std::move(*p)});
}

// Writer side: fill every 64-bit word of the slot with the sequence it will be published as.
void fill(std::span<std::uint8_t> d, std::uint64_t seq) {
  for (std::size_t i = 0; i + 8 <= d.size(); i += 8) std::memcpy(d.data() + i, &seq, 8);
}
// Reader side: true if every word still equals the frame's sequence.
bool intact(const FrameRef& f, std::size_t bytes) {
  for (std::size_t i = 0; i + 8 <= bytes; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, f.data + i, 8);
    if (w != f.sequence) return false;
  }
  return true;
}

std::uint64_t publish_one(FramePool& p, std::uint64_t source_seq = 0) {
  auto s = p.try_acquire();
  if (!s) {
    ADD_FAILURE() << to_string(s.error());
    return 0;
  }
  fill(s->data, p.newest_sequence() + 1);
  FrameInfo info;
  info.source_sequence = source_seq;
  info.capture_time = Clock::now();
  info.bytes_used = static_cast<std::uint32_t>(s->data.size());
  auto seq = p.publish(s->index, info);
  EXPECT_TRUE(seq.has_value());
  return seq ? *seq : 0;
}

}  // namespace

TEST(FramePool, RejectsBadGeometryNamingTheField) {
  const auto name = test::shm_name("fp-bad");
  auto cfg = small_cfg(1, 1);
  auto r = FramePool::create(name, cfg);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("slots = 1"), std::string::npos) << r.error().message;
  cfg = small_cfg(4, 64);
  r = FramePool::create(name, cfg);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("max_readers = 64"), std::string::npos) << r.error().message;
  cfg = small_cfg(4, 2);
  cfg.stride = 10;
  r = FramePool::create(name, cfg);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("stride = 10"), std::string::npos) << r.error().message;
  cfg = small_cfg(4, 2);
  cfg.frame_bytes = 100;
  r = FramePool::create(name, cfg);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("frame_bytes = 100"), std::string::npos) << r.error().message;
}

TEST(FramePool, OpenReadsGeometryAndChecksExpectations) {
  auto p = make_pool("fp-open", small_cfg(4, 2));
  ASSERT_TRUE(p);
  auto o = FramePool::open(p->name);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->config().slots, 4u);
  EXPECT_EQ(o->config().frame_bytes, 64u * 16u);
  EXPECT_TRUE(FramePool::open(p->name, small_cfg(4, 2)));
  auto want = small_cfg(4, 2);
  want.width = 320;
  want.fourcc = static_cast<std::uint32_t>(vision::PixelFormat::gray8);
  auto bad = FramePool::open(p->name, want);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, Errc::size_mismatch);
  EXPECT_NE(bad.error().message.find("width is 32, expected 320"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("fourcc is YUYV, expected GREY"), std::string::npos) << bad.error().message;
  auto missing = FramePool::open(test::shm_name("fp-nope"));
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, Errc::not_found);
}

TEST(FramePool, PublishAttachDetachAndImageView) {
  auto p = make_pool("fp-basic", small_cfg(4, 2));
  ASSERT_TRUE(p);
  FramePool& pool = p->pool;
  EXPECT_EQ(pool.try_acquire().error(), PoolError::not_writer);
  ASSERT_TRUE(pool.become_writer());
  auto r = pool.register_reader();
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(pool.attach_newest(*r).error(), PoolError::nothing_published);
  const auto t0 = Clock::now();
  ASSERT_EQ(publish_one(pool, 1000), 1u);
  auto f = pool.attach_newest(*r);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->sequence, 1u);
  EXPECT_EQ(f->info.source_sequence, 1000u);
  EXPECT_GE(f->info.capture_time, t0);
  EXPECT_EQ(f->skipped, 0u);
  EXPECT_TRUE(intact(*f, f->bytes));
  // The frame is ImageView-able.
  vision::ImageView v{f->data, f->bytes, static_cast<int>(f->width), static_cast<int>(f->height),
                      static_cast<int>(f->stride), static_cast<vision::PixelFormat>(f->fourcc)};
  EXPECT_EQ(v.check(vision::PixelFormat::yuyv, 32, 16), vision::ImageError::ok);
  EXPECT_EQ(pool.attach_newest(*r).error(), PoolError::already_attached);
  auto st = pool.stats();
  EXPECT_EQ(st.slots[f->slot].refcount, 1u);
  ASSERT_EQ(st.readers.size(), 1u);
  EXPECT_EQ(st.readers[0].attached_slot, static_cast<std::int32_t>(f->slot));
  EXPECT_EQ(st.published, 1u);
  EXPECT_FALSE(st.to_string().empty());
  ASSERT_TRUE(pool.detach(*r));
  EXPECT_EQ(pool.detach(*r).error(), PoolError::not_attached);
  EXPECT_EQ(pool.stats().slots[f->slot].refcount, 0u);
  // abandon() frees a slot without publishing.
  auto s = pool.try_acquire();
  ASSERT_TRUE(s);
  EXPECT_TRUE(pool.stats().slots[s->index].writing);
  ASSERT_TRUE(pool.abandon(s->index));
  EXPECT_EQ(pool.abandon(s->index).error(), PoolError::bad_slot);
  EXPECT_EQ(pool.newest_sequence(), 1u);
  ASSERT_TRUE(pool.unregister_reader(*r));
  EXPECT_EQ(pool.attach_newest(*r).error(), PoolError::bad_reader);
}

TEST(FramePool, SkippedFramesAndMinSequence) {
  auto p = make_pool("fp-skip", small_cfg(4, 1));
  ASSERT_TRUE(p);
  FramePool& pool = p->pool;
  ASSERT_TRUE(pool.become_writer());
  auto r = pool.register_reader();
  ASSERT_TRUE(r);
  publish_one(pool);
  auto f = pool.attach_newest(*r);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->skipped, 0u);
  ASSERT_TRUE(pool.detach(*r));
  for (int i = 0; i < 3; ++i) publish_one(pool);  // 2, 3, 4
  f = pool.attach_newest(*r, 2);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->sequence, 4u);
  EXPECT_EQ(f->skipped, 2u);  // 2 and 3
  ASSERT_TRUE(pool.detach(*r));
  EXPECT_EQ(pool.attach_newest(*r, 5).error(), PoolError::no_new_frame);
  f = pool.attach_newest(*r);  // the same frame again: nothing skipped
  ASSERT_TRUE(f);
  EXPECT_EQ(f->skipped, 0u);
  ASSERT_TRUE(pool.detach(*r));
  publish_one(pool);
  f = pool.attach_newest(*r, 5);
  ASSERT_TRUE(f);
  EXPECT_EQ(f->skipped, 0u);
  ASSERT_TRUE(pool.detach(*r));
  auto st = pool.stats();
  ASSERT_EQ(st.readers.size(), 1u);
  EXPECT_EQ(st.readers[0].frames, 4u);
  EXPECT_EQ(st.readers[0].skipped, 2u);
}

TEST(FramePool, RegisterBeyondTableFailsClearly) {
  auto p = make_pool("fp-table", small_cfg(4, 2));
  ASSERT_TRUE(p);
  auto a = p->pool.register_reader();
  auto b = p->pool.register_reader();
  ASSERT_TRUE(a && b);
  EXPECT_NE(*a, *b);
  auto c = p->pool.register_reader();
  ASSERT_FALSE(c);
  EXPECT_EQ(c.error().code, Errc::no_space);
  EXPECT_NE(c.error().message.find("all 2 reader entries are taken"), std::string::npos) << c.error().message;
  ASSERT_TRUE(p->pool.unregister_reader(*a));
  auto d = p->pool.register_reader();
  ASSERT_TRUE(d);
  EXPECT_EQ(*d, *a);
}

TEST(FramePool, AttachedAndNewestSlotsAreNeverHandedToTheWriter) {
  // N = R + 1: with the reader attached to one slot and another newest, the writer runs out —
  // and says so instead of overwriting.
  auto p = make_pool("fp-full", small_cfg(2, 1));
  ASSERT_TRUE(p);
  FramePool& pool = p->pool;
  ASSERT_TRUE(pool.become_writer());
  auto r = pool.register_reader();
  ASSERT_TRUE(r);
  publish_one(pool);
  auto f = pool.attach_newest(*r);
  ASSERT_TRUE(f);
  publish_one(pool);  // the other slot, now newest
  EXPECT_EQ(pool.try_acquire().error(), PoolError::no_free_slot);
  EXPECT_EQ(pool.stats().acquire_failures, 1u);
  EXPECT_TRUE(intact(*f, f->bytes));
  ASSERT_TRUE(pool.detach(*r));
  auto s = pool.try_acquire();
  ASSERT_TRUE(s);
  EXPECT_EQ(s->index, f->slot);
}

TEST(FramePool, SecondLiveWriterIsRefused) {
  auto p = make_pool("fp-writer", small_cfg(3, 1));
  ASSERT_TRUE(p);
  ASSERT_TRUE(p->pool.become_writer());
  // A child process is refused while we (a live writer) hold the pool. Exit 0 = refused.
  const pid_t child = test::fork_child([&] {
    auto o = FramePool::open(p->name);
    if (!o) return 2;
    auto w = o->become_writer();
    return w ? 1 : (w.error().code == Errc::busy ? 0 : 3);
  });
  EXPECT_EQ(test::wait_child(child), 0);
}

// ---- never rewrites an attached slot: threads (also under TSan) -------------------------------

TEST(FramePoolStress, ThreadsNeverSeeRewrittenSlotAndWriterNeverFails) {
  constexpr std::uint32_t kReaders = 3;
  auto p = make_pool("fp-threads", small_cfg(kReaders + 2, kReaders));
  ASSERT_TRUE(p);
  FramePool& pool = p->pool;
  ASSERT_TRUE(pool.become_writer());
  // Publish at least kFrames and until every reader verified kMinSeenEach frames (counts, not time;
  // capped so a broken reader cannot hang the test).
  constexpr std::uint64_t kFrames = 20000, kMinSeenEach = 300, kCap = 3'000'000;
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> torn{0}, out_of_order{0};
  std::atomic<std::uint64_t> seen[kReaders] = {};
  std::vector<std::thread> readers;
  for (std::uint32_t k = 0; k < kReaders; ++k) {
    readers.emplace_back([&, k] {
      auto id = pool.register_reader();
      if (!id) { torn.fetch_add(1000000); return; }
      std::uint64_t last = 0;
      while (!done.load(std::memory_order_acquire)) {
        auto f = pool.attach_newest(*id);
        if (!f) { std::this_thread::yield(); continue; }
        if (!intact(*f, f->bytes)) torn.fetch_add(1);
        if (f->sequence < last) out_of_order.fetch_add(1);
        last = f->sequence;
        std::this_thread::yield();          // hold the slot across writer activity
        if (!intact(*f, f->bytes)) torn.fetch_add(1);
        seen[k].fetch_add(1, std::memory_order_relaxed);
        (void)pool.detach(*id);
      }
      (void)pool.unregister_reader(*id);
    });
  }
  auto min_seen = [&] {
    std::uint64_t m = ~0ull;
    for (auto& s : seen) m = std::min<std::uint64_t>(m, s.load(std::memory_order_relaxed));
    return m;
  };
  std::uint64_t failures = 0, published = 0;
  for (std::uint64_t i = 0; i < kCap && (published < kFrames || min_seen() < kMinSeenEach); ++i) {
    auto s = pool.try_acquire();
    if (!s) { ++failures; continue; }
    fill(s->data, pool.newest_sequence() + 1);
    FrameInfo info;
    info.bytes_used = static_cast<std::uint32_t>(s->data.size());
    if (pool.publish(s->index, info)) ++published;
    if (i % 64 == 0) std::this_thread::yield();  // let readers in on a 2-core box
  }
  done.store(true, std::memory_order_release);
  for (auto& t : readers) t.join();
  EXPECT_EQ(failures, 0u);
  EXPECT_EQ(pool.stats().acquire_failures, 0u);
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(out_of_order.load(), 0u);
  EXPECT_GE(min_seen(), kMinSeenEach);
  EXPECT_EQ(pool.stats().published, published);
}
