// rt_task_wait_period: exact one-period advance, RTE_TMROVRN on late releases (the task is made
// late deterministically by busy-sleeping over several periods), catch-up versus skip, overrun
// counts, and rt_get_exectime. Assertions are on counts and orders, never on absolute latencies.
#include <atomic>
#include <thread>
#include <vector>

#include "rtai_test_env.hpp"

namespace {

constexpr RTIME kPeriodNs = 10'000'000;  // 10 ms
constexpr int kLateBy = 5;               // busy for 5.5 periods: releases k+1..k+5 pass

struct Task {
  RT_TASK* t = nullptr;
  Task() { t = rt_task_init_schmod(0, 50, 0, 0, SCHED_OTHER, 0xFF); }
  ~Task() {
    if (t) rt_task_delete(t);
  }
};

// Returns the overruns reported by the first late call and the number of consecutive late calls.
std::pair<unsigned long, int> late_burst(int policy) {
  Task task;
  EXPECT_NE(task.t, nullptr);
  EXPECT_EQ(rt_task_set_overrun_policy(task.t, policy), 0);
  EXPECT_EQ(rt_task_make_periodic_relative_ns(task.t, kPeriodNs, kPeriodNs), 0);
  // First release: normally on time, but a VM scheduling spike may make it late; that is counted
  // (RTE_TMROVRN), not hidden, and does not change what the burst below must show.
  const int first_rc = rt_task_wait_period();
  EXPECT_TRUE(first_rc == 0 || first_rc == RTE_TMROVRN) << first_rc;
  rt_busy_sleep(static_cast<int>(kLateBy * kPeriodNs + kPeriodNs / 2));
  unsigned long first_overruns = 0;
  int late = 0;
  for (int i = 0; i < 3 * kLateBy; ++i) {
    unsigned long ov = 0;
    const int rc = rt_task_wait_period_overruns(&ov);
    if (rc != RTE_TMROVRN) {
      EXPECT_EQ(rc, 0);
      break;
    }
    if (late == 0) first_overruns = ov;
    ++late;
  }
  return {first_overruns, late};
}

TEST(RtaiPeriodic, OnTimeWaitsReturnZeroAndAdvanceByExactlyOnePeriod) {
  Task task;
  ASSERT_NE(task.t, nullptr);
  const RTIME period = nano2count(kPeriodNs / 2);
  ASSERT_EQ(rt_task_make_periodic(task.t, rt_get_time() + period, period), 0);
  const RTIME first = next_period();
  RTIME prev = first;
  int zeros = 0;
  // At least 10 waits, and on until one is on time: a VM stall (or ctest -j load) longer than the
  // first ten periods makes all of them late (each catches up at once, RTE_TMROVRN).
  int n = 0;
  for (; n < 10 || (zeros == 0 && n < 200); ++n) {
    const int rc = rt_task_wait_period();
    EXPECT_TRUE(rc == 0 || rc == RTE_TMROVRN);  // a VM latency spike may make one late; counted, not hidden
    zeros += rc == 0;
    const RTIME next = next_period();
    EXPECT_EQ(next - prev, period) << "one period per call, exactly";
    prev = next;
  }
  EXPECT_EQ(prev - first, n * period);  // absolute releases: no drift
  EXPECT_GT(zeros, 0);
}

// RTAI's latency test: expected = start; each loop adds one period, then waits; the measured
// latency rt_get_time() - expected must never be negative (it was about -1 period when the first
// wait released at `start`).
TEST(RtaiPeriodic, FirstReleaseIsStartPlusPeriodAndLatenciesAreNeverNegative) {
  Task task;
  ASSERT_NE(task.t, nullptr);
  const RTIME period = nano2count(2'000'000);
  RTIME expected = rt_get_time() + 3 * period;
  const RTIME start = expected;
  ASSERT_EQ(rt_task_make_periodic(task.t, start, period), 0);
  EXPECT_GE(rt_get_time(), start) << "the caller making itself periodic waits until start";
  EXPECT_EQ(next_period(), start + period);
  int negative = 0, on_time = 0;
  for (int i = 0; i < 20; ++i) {
    expected += period;
    if (rt_task_wait_period() == 0) {
      ++on_time;
      negative += rt_get_time() < expected;
    }
  }
  EXPECT_GT(on_time, 0);
  EXPECT_EQ(negative, 0);
}

TEST(RtaiPeriodic, NullTaskIsTheCaller) {
  Task task;
  ASSERT_NE(task.t, nullptr);
  const RTIME period = nano2count(1'000'000);
  const RTIME start = rt_get_time() + period;
  ASSERT_EQ(rt_task_make_periodic(nullptr, start, period), 0);
  EXPECT_GE(rt_get_time(), start);
  const int rc = rt_task_wait_period();
  EXPECT_TRUE(rc == 0 || rc == RTE_TMROVRN) << rc;
  EXPECT_GE(rt_get_time(), start + period);
  ASSERT_EQ(rt_task_make_periodic_relative_ns(nullptr, 1'000'000, 1'000'000), 0);
  int no_task = 0;
  std::thread([&] { no_task = rt_task_make_periodic(nullptr, rt_get_time(), period); }).join();
  EXPECT_EQ(no_task, -EINVAL);  // a thread that is no task
}

TEST(RtaiPeriodic, AnotherTaskMadePeriodicIsReleasedAtStartPlusPeriodByItsFirstWait) {
  const RTIME period = nano2count(2'000'000);
  std::atomic<RT_TASK*> other{nullptr};
  std::atomic<bool> go{false};
  RTIME start = 0, woke = 0;
  std::thread th([&] {
    other.store(rt_task_init_schmod(0, 40, 0, 0, SCHED_OTHER, 0xFF));
    while (!go.load()) std::this_thread::yield();
    rt_task_wait_period();
    woke = rt_get_time();
    rt_task_delete(nullptr);
  });
  ASSERT_TRUE(rtai_test::eventually([&] { return other.load() != nullptr; }));
  start = rt_get_time() + period;
  ASSERT_EQ(rt_task_make_periodic(other.load(), start, period), 0);  // does not block the caller
  go.store(true);
  th.join();
  EXPECT_GE(woke, start + period);
}

TEST(RtaiPeriodic, CatchUpReturnsEveryMissedReleaseWithTimerOverrun) {
  const auto [first, late] = late_burst(RT_OVERRUN_CATCH_UP);
  EXPECT_GE(late, kLateBy);            // each passed release is returned once, late
  EXPECT_GE(first, unsigned(kLateBy)); // and the first call already knows how many passed
}

TEST(RtaiPeriodic, SkipJumpsToTheNewestReleaseAndReportsTheMissedCount) {
  const auto [skip_first, skip_late] = late_burst(RT_OVERRUN_SKIP);
  const auto [catch_first, catch_late] = late_burst(RT_OVERRUN_CATCH_UP);
  EXPECT_GE(skip_first, unsigned(kLateBy));
  EXPECT_GE(skip_late, 1);
  EXPECT_LT(skip_late, catch_late);  // skipping drops the backlog that catch-up works through
  (void)catch_first;
}

TEST(RtaiPeriodic, PeriodicModeRoundsPeriodsToTheTimerTick) {
  Task task;
  ASSERT_NE(task.t, nullptr);
  rt_set_periodic_mode();
  const RTIME tick = start_rt_timer(static_cast<int>(nano2count(1'000'000)));
  ASSERT_EQ(rt_task_make_periodic(task.t, rt_get_time() + tick, tick * 3 + tick / 3), 0);
  const RTIME a = next_period();
  rt_task_wait_period();
  EXPECT_EQ(next_period() - a, 3 * tick);  // 3.33 ticks -> 3 ticks
  stop_rt_timer();
  rt_set_oneshot_mode();
  ASSERT_EQ(rt_task_make_periodic(task.t, rt_get_time() + tick, tick * 3 + tick / 3), 0);
  const RTIME b = next_period();
  rt_task_wait_period();
  EXPECT_EQ(next_period() - b, tick * 3 + tick / 3);  // oneshot: exact
}

TEST(RtaiPeriodic, WaitWithoutPeriodOverrunsAndWithoutTaskIsAnError) {
  EXPECT_EQ(rt_task_wait_period(), RTE_OBJINV);  // no task
  Task task;
  ASSERT_NE(task.t, nullptr);
  EXPECT_EQ(rt_task_wait_period(), RTE_TMROVRN);  // RTAI: a task with no period is always late
  EXPECT_EQ(rt_task_set_overrun_policy(task.t, 7), -EINVAL);
  EXPECT_EQ(rt_task_make_periodic(reinterpret_cast<RT_TASK*>(&task), 0, 1), -EINVAL);  // not a task
}

TEST(RtaiExectime, CountsCpuTimeSinceTheTaskStarted) {
  Task task;
  ASSERT_NE(task.t, nullptr);
  ASSERT_EQ(rt_task_make_periodic_relative_ns(task.t, 0, kPeriodNs), 0);
  rt_busy_sleep(20'000'000);
  RTIME busy[3];
  rt_get_exectime(task.t, busy);
  EXPECT_GT(busy[0], 0);
  EXPECT_GT(busy[2], busy[1]);
  EXPECT_LE(busy[0], busy[2] - busy[1] + nano2count(1'000'000));  // CPU time <= elapsed time
  rt_sleep(nano2count(20'000'000));
  RTIME idle[3];
  rt_get_exectime(task.t, idle);
  // Sleeping adds elapsed time but (almost) no CPU time: the used fraction drops.
  const double f_busy = double(busy[0]) / double(busy[2] - busy[1]);
  const double f_idle = double(idle[0]) / double(idle[2] - idle[1]);
  EXPECT_LT(f_idle, f_busy);
  // Another thread may read it too.
  RTIME other[3] = {0, 0, 0};
  std::thread([&] { rt_get_exectime(task.t, other); }).join();
  EXPECT_GE(other[0], idle[0]);
}

}  // namespace
