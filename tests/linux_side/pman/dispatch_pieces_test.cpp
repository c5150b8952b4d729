// The rt/dispatch pieces PMAN is built from (and the vision dispatcher adopts): precedences as
// bit masks and as a table, cycle refusal, timing changes applied now or held for the next
// activation under the one release rule.
#include <gtest/gtest.h>

#include <vector>

#include "rt/dispatch/precedence.hpp"
#include "rt/dispatch/release_rule.hpp"
#include "rt/dispatch/timing_change.hpp"

namespace d = reflex::dispatch;

TEST(DispatchPrecedence, MasksReleaseOnlyWhenEveryPredecessorFinished) {
  const std::uint64_t required = d::precedence_bit(0) | d::precedence_bit(3);
  std::uint64_t met = 0;
  EXPECT_FALSE(d::precedences_met(required, met));
  met = d::predecessor_finished(met, 0);
  EXPECT_FALSE(d::precedences_met(required, met));
  met = d::predecessor_finished(met, 0);  // twice: still one predecessor
  EXPECT_FALSE(d::precedences_met(required, met));
  met = d::predecessor_finished(met, 3);
  EXPECT_TRUE(d::precedences_met(required, met));
  EXPECT_EQ(d::after_release(met), 0u);
  EXPECT_TRUE(d::precedences_met(0, 0)) << "no predecessors: always";
  EXPECT_EQ(d::precedence_bit(64), 0u);
  EXPECT_EQ(d::precedence_bit(-1), 0u);
}

TEST(DispatchPrecedence, TableRefusesCyclesAndForgetsRemovedProcesses) {
  d::PrecedenceTable t;
  d::PrecedenceTable::AddError why{};
  ASSERT_TRUE(t.add(0, 1));
  ASSERT_TRUE(t.add(1, 2));
  EXPECT_FALSE(t.add(2, 0, &why));
  EXPECT_EQ(why, d::PrecedenceTable::AddError::cycle);
  EXPECT_FALSE(t.add(4, 4, &why));
  EXPECT_EQ(why, d::PrecedenceTable::AddError::cycle);
  EXPECT_FALSE(t.add(0, 70, &why));
  EXPECT_EQ(why, d::PrecedenceTable::AddError::out_of_range);
  EXPECT_TRUE(t.ready(0));
  EXPECT_FALSE(t.ready(1));
  t.finished(0);
  EXPECT_TRUE(t.ready(1));
  EXPECT_FALSE(t.ready(2));
  t.released(1);
  EXPECT_FALSE(t.ready(1)) << "waits for its predecessor again";
  t.finished(1);
  EXPECT_TRUE(t.ready(2));
  t.remove(1);
  EXPECT_EQ(t.predecessors(2), 0u);
  EXPECT_TRUE(t.ready(2));
  EXPECT_TRUE(t.add(2, 0)) << "no cycle once 1 is gone";
}

TEST(DispatchTiming, ChecksAppliesAndHoldsChanges) {
  d::TimingChange c;
  EXPECT_EQ(d::check(c), d::TimingChangeError::no_field);
  c.fields = d::kTimingPeriod;
  c.value.period = 0;
  EXPECT_EQ(d::check(c), d::TimingChangeError::bad_period);
  c.fields = d::kTimingDeadline;
  c.value.deadline = 0;
  EXPECT_EQ(d::check(c), d::TimingChangeError::bad_deadline);
  d::Timing t{4, 1, 1000};
  c = d::TimingChange{static_cast<std::uint8_t>(d::kTimingPeriod | d::kTimingPhase), {2, 1, 0}};
  ASSERT_EQ(d::check(c), d::TimingChangeError::none);
  EXPECT_EQ(d::apply(t, c), d::kTimingPeriod) << "the phase did not change value";
  EXPECT_EQ(t.period, 2u);
  EXPECT_EQ(t.deadline, 1000u);
  d::PendingTiming p;
  p.hold({d::kTimingPeriod, {8, 0, 0}});
  p.hold({d::kTimingDeadline, {0, 0, 50}});  // merges
  EXPECT_EQ(p.change.fields, d::kTimingPeriod | d::kTimingDeadline);
  EXPECT_EQ(p.change.value.period, 8u);
  EXPECT_EQ(p.change.value.deadline, 50u);
}

TEST(DispatchTiming, APendingChangeTakesEffectAtTheNextActivationUnderTheOldTiming) {
  // period 4, phase 1: released at 1, 5, 9, ... A change to period 3 / phase 0 held at tick 2
  // waits for tick 5 (the next release under the old timing), which happens; then 6, 9, 12.
  d::Timing t{4, 1, 100};
  d::PendingTiming p;
  std::vector<std::uint64_t> released, applied;
  for (std::uint64_t tick = 0; tick < 14; ++tick) {
    if (tick == 2) p.hold({static_cast<std::uint8_t>(d::kTimingPeriod | d::kTimingPhase), {3, 0, 0}});
    const auto a = d::activate(tick, t, p);
    if (a.released) released.push_back(tick);
    if (a.applied_change) applied.push_back(tick);
  }
  EXPECT_EQ(released, (std::vector<std::uint64_t>{1, 5, 6, 9, 12}));
  EXPECT_EQ(applied, (std::vector<std::uint64_t>{5}));
  EXPECT_EQ(t.period, 3u);
  EXPECT_EQ(t.phase, 0u);
  EXPECT_FALSE(p.armed);
}
