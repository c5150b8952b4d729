// The dispatcher (the paper's process manager): which processes each frame of the default table
// (Table 2) releases, against a table written by hand; the overload policies; the release and
// completion protocol with a process, across threads.
#include "rt/dispatch/dispatcher.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "linux_side/pipeline/runtime.hpp"
#include "tests/rt/dispatch/dispatch_bench.hpp"

using namespace reflex;
using namespace reflex::dispatch;

namespace {

pipeline::RobotConfig default_config() {
  auto cfg = pipeline::load_config(std::string(REFLEX_SOURCE_DIR) + "/config/robot.yaml");
  EXPECT_TRUE(cfg.has_value()) << (cfg ? "" : cfg.error().message);
  return *cfg;
}

/// Names of the processes released on frame f, every camera, hard tasks included (they run on
/// every frame of their camera by definition).
std::set<std::string> released_on(const pipeline::RobotConfig& cfg, std::uint64_t f) {
  std::set<std::string> out;
  for (const auto& p : cfg.processes) {
    const auto fp = pipeline::frames_of(cfg, p);
    if (is_released(f, fp.period, fp.phase)) out.insert(p.name);
  }
  return out;
}

}  // namespace

TEST(Dispatcher, DefaultTableFirstSixteenFrames) {
  const auto cfg = default_config();
  // Written by hand from the periods/offsets (camera period 50 ms): KGoal every 2nd frame from 0,
  // BGoal/YGoal every 4th from 1/3, Line every 8th from 0, BPost/YPost every 16th from 2/4.
  const std::vector<std::set<std::string>> extra = {
      {"KGoal", "Line"}, {"BGoal"}, {"KGoal", "BPost"}, {"YGoal"}, {"KGoal", "YPost"}, {"BGoal"}, {"KGoal"}, {"YGoal"},
      {"KGoal", "Line"}, {"BGoal"}, {"KGoal"},          {"YGoal"}, {"KGoal"},          {"BGoal"}, {"KGoal"}, {"YGoal"},
  };
  const std::set<std::string> every = {"Avoid_Fr", "Avoid_Om", "Ball_Om", "Ball_Fr"};
  for (std::uint64_t f = 0; f < 16; ++f) {
    auto expected = every;
    expected.insert(extra[f].begin(), extra[f].end());
    const auto got = released_on(cfg, f);
    EXPECT_EQ(got, expected) << "frame " << f;
    // The paper: besides obstacle and ball processes, at most two others per frame.
    EXPECT_LE(got.size(), every.size() + 2) << "frame " << f;
  }
  for (std::uint64_t f = 0; f < 64; ++f) EXPECT_EQ(released_on(cfg, f), released_on(cfg, f + 16)) << "hyperperiod";
}

TEST(Dispatcher, ReleaseCountsMatchPeriods) {
  Bench b;
  b.add(1, 0);
  b.add(4, 1);
  b.add(16, 4);
  std::vector<int> count(3, 0);
  for (std::uint64_t f = 0; f < 160; ++f)
    for (std::size_t i = 0; i < 3; ++i) count[i] += (b.d.due(f) >> i) & 1u;
  EXPECT_EQ(count, (std::vector<int>{160, 40, 10}));
  EXPECT_EQ(b.d.due(0), 0b001u);
  EXPECT_EQ(b.d.due(3), 0b001u);
  EXPECT_EQ(b.d.due(4), 0b101u);
  EXPECT_EQ(b.d.due(5), 0b011u);
  EXPECT_EQ(b.d.due(20), 0b101u);
}

TEST(Dispatcher, SkipDropsWhileBusyAndTellsTheProcess) {
  Bench b(OverloadPolicy::skip);
  b.add(1, 0);
  auto in = b.inbox(0);
  in.reset();
  auto o = b.d.on_frame(0, Clock::now());
  EXPECT_EQ(o.released, 1u);
  EXPECT_EQ(b.slots[0]->wake.value(), 1u) << "a push wakes the process";
  // The process took it but is still working on it: frames 1 and 2 are dropped.
  Release r;
  std::uint32_t folded = 9;
  ASSERT_TRUE(in.take_newest(r, folded));
  EXPECT_EQ(folded, 0u);
  EXPECT_EQ(b.d.on_frame(1, Clock::now()).dropped, 1u);
  EXPECT_EQ(b.d.on_frame(2, Clock::now()).dropped, 1u);
  in.done(r.seq);
  EXPECT_EQ(b.d.on_frame(3, Clock::now()).released, 1u);
  ASSERT_TRUE(in.take_newest(r, folded));
  EXPECT_EQ(r.skipped_before, 2u) << "the process learns how many releases it missed";
  EXPECT_EQ(b.slots[0]->dropped.load(), 2u);
  EXPECT_EQ(b.slots[0]->released.load(), 4u);
}

TEST(Dispatcher, CoalesceQueuesAndTheProcessFoldsToTheNewest) {
  Bench b(OverloadPolicy::coalesce);
  b.add(1, 0, 4);
  auto in = b.inbox(0);
  in.reset();
  for (std::uint64_t f = 0; f < 3; ++f) EXPECT_EQ(b.d.on_frame(f, Clock::now()).released, 1u);
  Release r;
  std::uint32_t folded = 0;
  ASSERT_TRUE(in.take_newest(r, folded));
  EXPECT_EQ(folded, 2u);
  EXPECT_EQ(r.seq, 3u) << "the newest release";
  in.done(r.seq);
  // A full ring drops (and counts) instead of blocking the hard task.
  for (std::uint64_t f = 3; f < 3 + 6; ++f) (void)b.d.on_frame(f, Clock::now());
  EXPECT_EQ(b.slots[0]->dropped.load(), 2u);
  EXPECT_EQ(b.slots[0]->released.load(), 9u);
}

TEST(Dispatcher, ARestartedProcessIsIdleForTheDispatcher) {
  Bench b(OverloadPolicy::skip);
  b.add(1, 0);
  (void)b.d.on_frame(0, Clock::now());  // pushed, never completed: its process died
  EXPECT_EQ(b.d.on_frame(1, Clock::now()).dropped, 1u) << "busy";
  auto in = b.inbox(0);
  in.reset();  // the restarted process
  Release r;
  std::uint32_t folded = 0;
  EXPECT_FALSE(in.take_newest(r, folded)) << "the dead one's release is dropped";
  EXPECT_EQ(b.d.on_frame(2, Clock::now()).released, 1u);
}

TEST(Dispatcher, ProtocolAcrossThreads) {
  Bench b(OverloadPolicy::skip);
  b.add(1, 0);
  auto in = b.inbox(0);
  in.reset();
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> done{0};
  std::uint64_t last_seq = 0;
  bool ordered = true;
  std::thread proc([&] {
    while (!stop.load()) {
      const auto seen = in.wake().value();
      Release r;
      std::uint32_t folded = 0;
      if (!in.take_newest(r, folded)) {
        (void)in.wake().wait(seen, Clock::now() + std::chrono::milliseconds(20));
        continue;
      }
      ordered &= r.seq > last_seq;
      last_seq = r.seq;
      ++done;
      in.done(r.seq);
    }
  });
  std::uint64_t released = 0, dropped = 0;
  for (std::uint64_t f = 0; f < 20000; ++f) {
    const auto o = b.d.on_frame(f, Clock::now());
    released += o.released != 0;
    dropped += o.dropped != 0;
  }
  while (b.slots[0]->done_seq.load() < b.slots[0]->pushed_seq.load()) std::this_thread::yield();
  stop = true;
  proc.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(released + dropped, 20000u);
  EXPECT_EQ(b.slots[0]->pushed_seq.load(), released);
  EXPECT_EQ(done.load(), released) << "every pushed release was run once (skip policy: never two pending)";
}
