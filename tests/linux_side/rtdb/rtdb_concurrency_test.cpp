// RTDB under concurrency: a writer process and a reader process (fork) on one region, a writer
// thread against reader threads, and a writer that died mid-write (reader gives up, no hang).
// Each write k stores k in every word, so a torn read shows as unequal words; k must equal the
// version the read reports, and both only grow.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "linux_side/rtdb/rtdb.hpp"
#include "shared/rtdb_layout.hpp"
#include "shared/shm_region.hpp"

namespace rtdb = reflex::rtdb;
using namespace std::chrono_literals;

namespace {

template <std::size_t N>
struct Pattern {
  std::array<std::uint64_t, N / 8> w;
  void fill(std::uint64_t k) { w.fill(k); }
  bool consistent() const {
    for (auto x : w)
      if (x != w[0]) return false;
    return true;
  }
};
using P64 = Pattern<64>;
using P4k = Pattern<4096>;

constexpr const char* kConf = R"(
AGENTS = me, mate;
ITEM SMALL { datatype = Pattern64; }
ITEM BIG { datatype = Pattern4k; }
SCHEMA S { shared = SMALL, BIG; }
ASSIGNMENT { schema = S; agents = me, mate; }
)";
constexpr int SMALL = 0, BIG = 1, ME = 0;

const rtdb::TypeRegistry& types() {
  static const rtdb::TypeRegistry t = [] {
    rtdb::TypeRegistry r = rtdb::TypeRegistry::builtin();
    r.add("Pattern64", sizeof(P64));
    r.add("Pattern4k", sizeof(P4k));
    return r;
  }();
  return t;
}

rtdb::Rtdb open_db(const std::string& name) {
  auto cfg = rtdb::parse_config(kConf, "pattern.conf");
  EXPECT_TRUE(cfg);
  rtdb::OpenOptions o;
  o.agent = "me";
  o.region_name = name;
  o.types = &types();
  auto db = rtdb::Rtdb::open(std::move(*cfg), o);
  if (!db) ADD_FAILURE() << db.error().message;
  return std::move(*db);
}

class RtdbConcurrency : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = "reflex.rtdb.test.conc." + std::to_string(::getpid()) + "." +
            ::testing::UnitTest::GetInstance()->current_test_info()->name();
    (void)rtdb::Rtdb::remove(name_);
  }
  void TearDown() override { (void)rtdb::Rtdb::remove(name_); }
  std::string name_;
};

constexpr std::uint64_t kWrites = 20000;

}  // namespace

TEST_F(RtdbConcurrency, TwoProcessesWriterAndReaderSeeConsistentValuesAndGrowingAges) {
  auto db = open_db(name_);
  int done[2];
  ASSERT_EQ(::pipe(done), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // writer process: its own mapping of the region
    ::close(done[0]);
    auto w = open_db(name_);
    P64 s;
    P4k b;
    int rc = 0;
    for (std::uint64_t k = 1; k <= kWrites; ++k) {
      s.fill(k);
      b.fill(k);
      if (!w.put(SMALL, s) || !w.put(BIG, b)) rc = 3;
    }
    const char c = 'd';
    if (::write(done[1], &c, 1) != 1) rc = 4;
    ::_exit(rc);
  }
  ::close(done[1]);
  std::uint64_t last_small = 0, last_big = 0, reads = 0, torn = 0, mismatched = 0;
  P64 s;
  P4k b;
  while (last_small < kWrites || last_big < kWrites) {
    if (auto r = db.get<P64>(ME, SMALL)) {
      ++reads;
      if (!r->value.consistent()) ++torn;
      if (r->value.w[0] != r->version) ++mismatched;
      EXPECT_GE(r->version, last_small);
      last_small = r->version;
      s = r->value;
    }
    if (auto r = db.get<P4k>(ME, BIG)) {
      ++reads;
      if (!r->value.consistent()) ++torn;
      if (r->value.w[0] != r->version) ++mismatched;
      EXPECT_GE(r->version, last_big);
      last_big = r->version;
      b = r->value;
    }
    int st = 0;
    if (::waitpid(child, &st, WNOHANG) == child) {  // writer gone: its last values must be there
      ASSERT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0) << "writer status " << st;
      auto fs = db.get<P64>(ME, SMALL);
      auto fb = db.get<P4k>(ME, BIG);
      ASSERT_TRUE(fs && fb);
      EXPECT_EQ(fs->version, kWrites);
      EXPECT_EQ(fb->version, kWrites);
      last_small = fs->version;
      last_big = fb->version;
      break;
    }
  }
  char c = 0;
  ASSERT_EQ(::read(done[0], &c, 1), 1);
  ::close(done[0]);
  int st = 0;
  ::waitpid(child, &st, 0);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(mismatched, 0u);
  EXPECT_GT(reads, 0u);
  // Writer done: the age of the same version grows with time.
  auto a1 = db.get<P64>(ME, SMALL);
  ASSERT_TRUE(a1);
  const auto t0 = reflex::Clock::now();
  while (reflex::Clock::now() - t0 < 2ms) {
  }
  auto a2 = db.get<P64>(ME, SMALL);
  ASSERT_TRUE(a2);
  EXPECT_EQ(a2->version, a1->version);
  EXPECT_GT(a2->age, a1->age);
  EXPECT_GE(a2->age - a1->age, 2ms);
}

TEST_F(RtdbConcurrency, WriterThreadAgainstReaderThreads) {
  auto db = open_db(name_);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> torn{0}, mismatched{0}, backwards{0}, reads{0};
  auto reader = [&] {
    std::uint64_t last = 0;
    while (!stop.load(std::memory_order_acquire)) {
      if (auto r = db.get<P64>(ME, SMALL)) {
        reads.fetch_add(1, std::memory_order_relaxed);
        if (!r->value.consistent()) torn.fetch_add(1);
        if (r->value.w[0] != r->version) mismatched.fetch_add(1);
        if (r->version < last) backwards.fetch_add(1);
        last = r->version;
      }
      if (auto r = db.get<P4k>(ME, BIG)) {
        if (!r->value.consistent()) torn.fetch_add(1);
        if (r->value.w[0] != r->version) mismatched.fetch_add(1);
      }
    }
  };
  std::thread r1(reader), r2(reader);
  P64 s;
  P4k b;
  std::uint64_t busy = 0;
  for (std::uint64_t k = 1; k <= kWrites / 4; ++k) {
    s.fill(k);
    b.fill(k);
    if (!db.put(SMALL, s) || !db.put(BIG, b)) ++busy;
  }
  stop.store(true, std::memory_order_release);
  r1.join();
  r2.join();
  EXPECT_EQ(busy, 0u);  // one writer never meets a busy cell: readers cannot block it
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(mismatched.load(), 0u);
  EXPECT_EQ(backwards.load(), 0u);
  EXPECT_EQ(db.get<P64>(ME, SMALL)->version, kWrites / 4);
}

TEST_F(RtdbConcurrency, WriterStuckOrDeadMidWriteNeverBlocksReaders) {
  namespace L = reflex::rtdb_layout;
  auto db = open_db(name_);
  P64 s;
  s.fill(1);
  ASSERT_TRUE(db.put(SMALL, s));
  const auto info = reflex::shm::Region::inspect(name_);
  ASSERT_TRUE(info.exists);
  auto raw = reflex::shm::Region::open(name_, L::kKind, L::kLayoutVersion, static_cast<std::size_t>(info.payload_size));
  ASSERT_TRUE(raw) << raw.error().message;
  auto* h = static_cast<L::DbHeader*>(raw->payload());
  const std::int32_t slot = h->index[ME][SMALL];
  ASSERT_NE(slot, L::kNoSlot);
  const auto* slots = reinterpret_cast<const L::SlotRecord*>(static_cast<std::byte*>(raw->payload()) + h->slots_offset);
  const L::ItemRef item = L::item_at(raw->payload(), slots[slot]);
  // Leave the next cell as a writer process does that stops (preempted, or killed) mid-write.
  auto stop_mid_write = [&](pid_t writer) {
    item.header->writer_pid.store(writer);
    item.cell(item.header->latest.load() + 1)->seq.fetch_add(1);
  };

  // 1. A live writer is stuck mid-write: readers still get the previous complete value, at once.
  stop_mid_write(::getppid());
  auto g = db.get<P64>(ME, SMALL);
  ASSERT_TRUE(g) << rtdb::to_string(g.error());
  EXPECT_EQ(g->value.w[3], 1u);
  EXPECT_EQ(g->version, 1u);
  auto p = db.put(SMALL, s);  // a second writer is refused, not corrupting the cell
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error(), rtdb::DbError::busy);

  // 2. That writer died: the next put reclaims the cell; readers see the new value.
  const pid_t dead = ::fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) ::_exit(0);
  ASSERT_EQ(::waitpid(dead, nullptr, 0), dead);
  item.header->writer_pid.store(dead);
  s.fill(2);
  ASSERT_TRUE(db.put(SMALL, s));
  auto g2 = db.get<P64>(ME, SMALL);
  ASSERT_TRUE(g2);
  EXPECT_EQ(g2->value.w[7], 2u);
  EXPECT_EQ(g2->version, 2u);
  EXPECT_TRUE(g2->value.consistent());
  // 3. The other item is unaffected throughout.
  P4k b;
  b.fill(9);
  EXPECT_TRUE(db.put(BIG, b));
  EXPECT_EQ(db.get<P4k>(ME, BIG)->value.w[9], 9u);
}
