// LatestCell: unit behaviour, and the torn-read stress — the writer stores structs whose every word
// equals the same counter, readers check that all words are equal (two threads, also under TSan;
// and two processes over a shm region).
#include "shared/latest_cell.hpp"

#include <sched.h>

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "shared/shm_region.hpp"
#include "test_util.hpp"

using namespace reflex;

namespace {

#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr std::uint64_t kWrites = 50'000;
#else
constexpr std::uint64_t kWrites = 500'000;
#endif

struct Wide {
  std::uint64_t w[32];  // 256 bytes: many words for a torn read to show up in
};

void fill(Wide& v, std::uint64_t c) {
  for (auto& x : v.w) x = c;
}
bool consistent(const Wide& v) {
  for (auto x : v.w)
    if (x != v.w[0]) return false;
  return true;
}

}  // namespace

TEST(LatestCell, WriteReadVersion) {
  LocalLatestCell<Wide> local;
  auto& c = local.cell();
  EXPECT_EQ(c.version(), 0u);
  Wide v{};
  fill(v, 7);
  c.write(v);
  EXPECT_EQ(c.version(), 1u);
  Wide r = c.read();
  EXPECT_TRUE(consistent(r));
  EXPECT_EQ(r.w[0], 7u);
  EXPECT_TRUE(c.try_read(r));
}

TEST(LatestCell, OddSequenceMeansWriteInProgress) {
  alignas(64) std::byte mem[SeqCellRaw::bytes_for(16)];
  auto* raw = SeqCellRaw::init(mem, 16);
  const char msg[16] = "fifteen chars!!";
  raw->write(msg, sizeof msg);
  char out[16] = {};
  ASSERT_TRUE(raw->try_read(out, sizeof out));
  EXPECT_STREQ(out, msg);
  raw->seq.fetch_add(1);  // simulate a writer in the middle of a write
  EXPECT_FALSE(raw->try_read(out, sizeof out));
  raw->seq.fetch_add(1);
  EXPECT_TRUE(raw->try_read(out, sizeof out));
  // Payload that is not a multiple of 8 bytes round-trips too.
  const char odd[5] = {'a', 'b', 'c', 'd', 'e'};
  auto* small = SeqCellRaw::init(mem, 5);
  small->write(odd, 5);
  char back[5] = {};
  small->read(back, 5);
  EXPECT_EQ(std::memcmp(odd, back, 5), 0);
}

TEST(LatestCellStress, TwoThreadReadersNeverSeeATornValue) {
  LocalLatestCell<Wide> local;
  auto& cell = local.cell();
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> torn{0}, backwards{0}, reads{0};
  std::vector<std::thread> readers;
  for (int k = 0; k < 2; ++k)
    readers.emplace_back([&] {
      std::uint64_t last = 0;
      while (!done.load(std::memory_order_acquire)) {
        const Wide v = cell.read();
        if (!consistent(v)) torn.fetch_add(1);
        if (v.w[0] < last) backwards.fetch_add(1);
        last = v.w[0];
        reads.fetch_add(1, std::memory_order_relaxed);
      }
    });
  Wide v{};
  for (std::uint64_t i = 1; i <= kWrites; ++i) {
    fill(v, i);
    cell.write(v);
  }
  // Make sure readers overlap with writes: keep writing until they have read a good number.
  for (std::uint64_t i = kWrites + 1; reads.load() < 10000; ++i) {
    fill(v, i);
    cell.write(v);
  }
  done.store(true, std::memory_order_release);
  for (auto& t : readers) t.join();
  EXPECT_EQ(torn.load(), 0u);
  EXPECT_EQ(backwards.load(), 0u);
}

TEST(LatestCellStress, TwoProcessesNeverSeeATornValue) {
  const auto name = test::shm_name("cell");
  (void)shm::Region::unlink(name);
  struct Layout {
    std::atomic<std::uint64_t> done;
    std::uint8_t pad[56];
    alignas(64) std::byte cell[LatestCell<Wide>::bytes()];
  };
  auto region = shm::Region::create(name, "reflex.test.cell", 1, sizeof(Layout));
  ASSERT_TRUE(region) << region.error().message;
  auto* lay = static_cast<Layout*>(region->payload());
  auto cell = LatestCell<Wide>::create(lay->cell);
  // Child reads; exit code 0 = never torn and never backwards, 1 = torn, 2 = backwards.
  const pid_t child = test::fork_child([&] {
    auto r = shm::Region::open(name, "reflex.test.cell", 1, sizeof(Layout));
    if (!r) return 3;
    auto* l = static_cast<Layout*>(r->payload());
    auto c = LatestCell<Wide>::attach(l->cell);
    std::uint64_t last = 0;
    int rc = 0;
    while (l->done.load(std::memory_order_acquire) == 0) {
      const Wide v = c.read();
      if (!consistent(v)) rc = 1;
      if (v.w[0] < last) rc = 2;
      last = v.w[0];
    }
    return rc;
  });
  ASSERT_GT(child, 0);
  Wide v{};
  for (std::uint64_t i = 1; i <= kWrites; ++i) {
    fill(v, i);
    cell.write(v);
    if (i % 1024 == 0) ::sched_yield();
  }
  lay->done.store(1, std::memory_order_release);
  EXPECT_EQ(test::wait_child(child), 0);
  (void)shm::Region::unlink(name);
}
