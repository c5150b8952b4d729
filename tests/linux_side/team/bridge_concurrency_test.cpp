// The bridge's two threads: Cyclone's receive thread runs the listeners (validation, the store
// write, TDMA and liveliness updates) while the owner thread sleeps in poll() and sends, and a third
// thread reads the status. Two Bridges in one process over loopback, with in-memory stores; built
// with TSan in the concurrency suite, so any access to the shared state outside the bridge's mutex
// is reported.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <map>
#include <mutex>
#include <thread>

#include "linux_side/team/bridge.hpp"

using namespace std::chrono_literals;
using namespace reflex;
using namespace reflex::team;

namespace {
class MemStore final : public ItemStore {
 public:
  explicit MemStore(std::uint8_t fill) : own_(48, std::byte{fill}) {}
  std::optional<OwnSample> read_own(int, std::span<std::byte> out) noexcept override {
    std::memcpy(out.data(), own_.data(), std::min(out.size(), own_.size()));
    return OwnSample{std::chrono::milliseconds(3), 1};
  }
  bool write_remote(int agent, int id, std::span<const std::byte> bytes, Duration) noexcept override {
    std::lock_guard lk(mu_);  // a store of its own: the RTDB's remote write is lock-free
    remote_[{agent, id}].assign(bytes.begin(), bytes.end());
    ++writes_;
    return true;
  }
  std::uint64_t writes() const {
    std::lock_guard lk(mu_);
    return writes_;
  }
  std::vector<std::byte> remote(int agent, int id) const {
    std::lock_guard lk(mu_);
    auto it = remote_.find({agent, id});
    return it == remote_.end() ? std::vector<std::byte>{} : it->second;
  }

 private:
  std::vector<std::byte> own_;
  mutable std::mutex mu_;
  std::map<std::pair<int, int>, std::vector<std::byte>> remote_;
  std::uint64_t writes_ = 0;
};

TeamSchema schema(const std::string& team) {
  TeamSchema s;
  s.team = team;
  s.item_count = 1;
  s.agents = {{"BASE_STATION", {}}, {"robot1", {{0, "BALL", 48, 50ms}}}, {"robot2", {{0, "BALL", 48, 50ms}}}};
  return s;
}
}  // namespace

TEST(TeamBridgeConcurrency, ListenersOwnerThreadsAndStatusReadersShareTheStateSafely) {
  TeamConfig cfg;
  cfg.team = "cc" + std::to_string(getpid());
  cfg.domain = 200 + static_cast<int>(getpid() % 30);
  cfg.profile = REFLEX_SOURCE_DIR "/config/dds/loopback.xml";
  MemStore s1(0x11), s2(0x22);
  cfg.agent = "robot1";
  auto b1 = Bridge::create(cfg, schema(cfg.team), 1, s1);
  ASSERT_TRUE(b1.has_value()) << b1.error().message;
  cfg.agent = "robot2";
  auto b2 = Bridge::create(cfg, schema(cfg.team), 2, s2);
  ASSERT_TRUE(b2.has_value()) << b2.error().message;
  std::atomic<bool> stop{false};
  auto owner = [&](Bridge& b) {
    while (!stop.load(std::memory_order_relaxed)) b.poll(20ms);
  };
  std::thread t1(owner, std::ref(**b1)), t2(owner, std::ref(**b2));
  std::thread reader([&] {
    while (!stop.load(std::memory_order_relaxed)) {
      (void)(*b1)->status_json();
      (void)(*b2)->status_table();
      std::this_thread::sleep_for(5ms);  // a status printer's pace
    }
  });
  const auto until = std::chrono::steady_clock::now() + 20s;
  while (std::chrono::steady_clock::now() < until && ((*b1)->tdma().alive_count() < 2 || (*b2)->tdma().alive_count() < 2 ||
                                                      s1.writes() < 20 || s2.writes() < 20))
    std::this_thread::sleep_for(20ms);  // polling the outcome
  stop = true;
  t1.join();
  t2.join();
  reader.join();
  EXPECT_EQ((*b1)->tdma().alive_count(), 2);
  EXPECT_EQ((*b2)->tdma().alive_count(), 2);
  EXPECT_GE(s1.writes(), 20u);
  EXPECT_GE(s2.writes(), 20u);
  EXPECT_EQ(s1.remote(2, 0), std::vector<std::byte>(48, std::byte{0x22}));
  EXPECT_EQ(s2.remote(1, 0), std::vector<std::byte>(48, std::byte{0x11}));
  EXPECT_NE((*b1)->tdma().rank(), (*b2)->tdma().rank());
  EXPECT_EQ((*b1)->counters().total_rejected(), 0u);
}
