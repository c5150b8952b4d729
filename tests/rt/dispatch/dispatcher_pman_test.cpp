// What the dispatcher gained from CAMBADA's PMAN, frame by frame against expected sequences:
// precedences (a due successor waits for its predecessor's completion and is released by poll()
// or the next frame, counted as held, flagged in its release), and on-line timing changes through
// the TimingMailbox, applied now or at the next activation (counted, flagged, period and deadline
// carried in the release).
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "rt/dispatch/dispatcher.hpp"
#include "tests/rt/dispatch/dispatch_bench.hpp"

using namespace reflex;
using namespace reflex::dispatch;
using namespace std::chrono_literals;

namespace {

TimePoint at(std::uint64_t frame) { return TimePoint(std::chrono::milliseconds(50 * frame)); }

// Completes everything process i was released (the process side).
std::vector<Release> run_all(Bench& b, std::size_t i) {
  auto in = b.inbox(i);
  std::vector<Release> got;
  Release r;
  std::uint32_t folded = 0;
  while (in.take_newest(r, folded)) {
    got.push_back(r);
    in.done(r.seq);
  }
  return got;
}

}  // namespace

TEST(DispatcherPrecedence, ASuccessorWaitsForItsPredecessorAndIsReleasedWhenItCompletes) {
  Bench b;
  const auto pred = b.add(2, 0), succ = b.add(1, 0);
  ASSERT_TRUE(b.d.add_precedence(pred, succ));
  EXPECT_FALSE(b.d.add_precedence(succ, pred)) << "a cycle";
  EXPECT_FALSE(b.d.add_precedence(0, 9));
  // Frame 0: both due; succ held. pred completes; poll releases succ at once.
  auto o = b.d.on_frame(0, at(0));
  EXPECT_EQ(o.due, 0b11u);
  EXPECT_EQ(o.released, 0b01u);
  EXPECT_EQ(o.held, 0b10u);
  EXPECT_EQ(b.d.held(), 0b10u);
  EXPECT_TRUE(run_all(b, succ).empty());
  EXPECT_EQ(run_all(b, pred).size(), 1u);
  EXPECT_EQ(b.d.poll(at(0) + 10ms), 0b10u);
  auto s0 = run_all(b, succ);
  ASSERT_EQ(s0.size(), 1u);
  EXPECT_EQ(s0[0].at, at(0) + 10ms);
  EXPECT_TRUE(s0[0].flags & kReleaseHeld);
  // Frame 1: succ due, pred not: held (its predecessor has not run again since).
  o = b.d.on_frame(1, at(1));
  EXPECT_EQ(o.held, 0b10u);
  // Frame 2: pred due again; succ due again while still held: that one is dropped, the held one
  // is still waiting; pred completes, the next frame's poll releases it.
  o = b.d.on_frame(2, at(2));
  EXPECT_EQ(o.released, 0b01u);
  EXPECT_EQ(o.dropped, 0b10u);
  EXPECT_EQ(run_all(b, pred).size(), 1u);
  o = b.d.on_frame(3, at(3));
  EXPECT_EQ(o.released, 0b10u) << "released by the frame's poll, before its due processing";
  EXPECT_EQ(o.due, 0b10u);
  EXPECT_EQ(o.held, 0b10u) << "due again on 3: waits for pred's next completion (it runs at pred's rate)";
  EXPECT_EQ(b.slots[succ]->held.load(), 3u);
  EXPECT_EQ(b.slots[pred]->held.load(), 0u);
}

TEST(DispatcherTiming, ChangesNowOrAtTheNextActivationThroughTheMailbox) {
  TimingMailbox box{};
  Bench b;
  const auto t = b.add(4, 1, 8, &box);  // released on 1, 5, 9, ...
  std::vector<std::uint64_t> released;
  auto frame = [&](std::uint64_t n) {
    const auto o = b.d.on_frame(n, at(n));
    if (o.released) released.push_back(n);
    for (const auto& r : run_all(b, t)) EXPECT_EQ(r.period, b.d.timing(t).period);
  };
  for (std::uint64_t n = 0; n < 3; ++n) frame(n);
  // At frame 3: period 3, phase 0, deadline 20 ms, at the next activation (frame 5, which happens).
  box.post(kTimingPeriod | kTimingPhase | kTimingDeadline, true, 3, 0, 20'000);
  for (std::uint64_t n = 3; n < 10; ++n) frame(n);
  EXPECT_EQ(b.d.timing(t).period, 3u);
  EXPECT_EQ(b.slots[t]->timing_changes.load(), 1u);
  // Now: period 2 from frame 10 on (10, 12, 14 ...).
  box.post(kTimingPeriod, false, 2, 0, 0);
  for (std::uint64_t n = 10; n < 15; ++n) frame(n);
  EXPECT_EQ(released, (std::vector<std::uint64_t>{1, 5, 6, 9, 10, 12, 14}));
  EXPECT_EQ(b.slots[t]->timing_changes.load(), 2u);
  // A malformed request is ignored; a repeated one is taken once.
  box.post(kTimingPeriod, false, 0, 0, 0);
  frame(15);
  EXPECT_EQ(b.d.timing(t).period, 2u);
  EXPECT_EQ(b.slots[t]->timing_changes.load(), 2u);
}

TEST(DispatcherTiming, ReleasesCarryTheFlagsThePeriodAndTheDeadline) {
  TimingMailbox box{};
  Bench b;
  const auto t = b.add(1, 0, 8, &box);
  (void)b.d.on_frame(0, at(0));
  auto r0 = run_all(b, t);
  ASSERT_EQ(r0.size(), 1u);
  EXPECT_EQ(r0[0].flags, 0u);
  EXPECT_EQ(r0[0].deadline, TimePoint{}) << "no deadline given: the process decides";
  box.post(kTimingDeadline, false, 0, 0, 7'000);
  (void)b.d.on_frame(1, at(1));
  auto r1 = run_all(b, t);
  ASSERT_EQ(r1.size(), 1u);
  EXPECT_TRUE(r1[0].flags & kReleaseTimingChanged);
  EXPECT_EQ(r1[0].deadline, at(1) + 7ms);
  EXPECT_EQ(r1[0].period, 1u);
  (void)b.d.on_frame(2, at(2));
  EXPECT_EQ(run_all(b, t)[0].flags, 0u) << "flagged once";
}
