// Priority order: two tasks pinned to one CPU and released together (same start, same period) run
// highest RTAI priority first in every period. The observed trace is compared with the expected
// sequence. Needs SCHED_FIFO (skips with the reason otherwise).
#include <algorithm>
#include <atomic>
#include <string>
#include <vector>

#include "rtai_sem.h"
#include "rtai_test_env.hpp"

namespace {

constexpr int kPeriods = 20;

// One run: the trace of who ran in each period, and whether any release was late (RTE_TMROVRN).
struct Outcome {
  std::string trace;
  bool late = false;
  int hard = 0;
};

Outcome release_together() {
  const RTIME period = nano2count(5'000'000);
  const RTIME start = rt_get_time() + nano2count(200'000'000);  // both tasks are waiting well before
  char trace[2 * kPeriods + 8] = {};
  std::atomic<int> n{0};
  std::atomic<int> hard{0};
  std::atomic<bool> late{false};
  auto body = [&](char id, int prio) {
    RT_TASK* t = rt_task_init_schmod(0, prio, 0, 0, SCHED_FIFO, 0x1);  // both on CPU 0
    if (!t) return;
    rt_make_hard_real_time();
    hard += rt_is_hard_real_time(t);
    rt_task_make_periodic(t, start, period);
    for (int k = 0; k < kPeriods; ++k) {
      if (rt_task_wait_period() != 0) late = true;
      const int i = n.fetch_add(1);
      if (i < static_cast<int>(sizeof trace) - 1) trace[i] = id;
      rt_busy_sleep(200'000);  // some work, so that running order matters
    }
    rt_make_soft_real_time();
    rt_task_delete(t);
  };
  // The low-priority task is created first, so creation order cannot explain the result.
  std::thread low(body, 'L', 20);
  std::thread high(body, 'H', 10);
  low.join();
  high.join();
  return Outcome{trace, late.load(), hard.load()};
}

TEST(RtaiPriority, TasksReleasedTogetherRunHighestPriorityFirst) {
  if (!rtai_test::fifo_permitted())
    GTEST_SKIP() << "SCHED_FIFO is not permitted here (run as root or grant CAP_SYS_NICE / ulimit -r 99)";
  // A VM stall longer than a period makes both tasks late; the high one then catches up all its
  // missed releases at once before the low one runs (RTAI's order too), so the trace of a run with
  // a late release says nothing about release order: such a run is repeated. Of a run without a
  // late release, only the large effect is asserted: each task ran every period, and the high one
  // first in at least 90 % of them (a wrong priority mapping gives about half, or none).
  for (int attempt = 0; attempt < 5; ++attempt) {
    const Outcome run = release_together();
    ASSERT_EQ(run.hard, 2) << "rt_make_hard_real_time did not get SCHED_FIFO";
    if (run.late) continue;
    ASSERT_EQ(run.trace.size(), 2u * kPeriods) << run.trace;
    EXPECT_EQ(std::count(run.trace.begin(), run.trace.end(), 'H'), kPeriods) << run.trace;
    int high_first = 0;
    for (int k = 0; k < kPeriods; ++k) high_first += run.trace.compare(2u * k, 2, "HL") == 0 ? 1 : 0;
    EXPECT_GE(high_first, kPeriods * 9 / 10) << run.trace;
    return;
  }
  GTEST_SKIP() << "every run had a late release (this machine stalls for longer than 5 ms)";
}

TEST(RtaiPriority, HardRealTimeMapsRtaiPriorityAndCpuMask) {
  if (!rtai_test::fifo_permitted())
    GTEST_SKIP() << "SCHED_FIFO is not permitted here (run as root or grant CAP_SYS_NICE / ulimit -r 99)";
  int policy = -1, prio = -1, hard = -1, cpus = -1, policy_soft = -1;
  std::thread([&] {
    RT_TASK* t = rt_task_init_schmod(0, 7, 0, 0, SCHED_OTHER, 0x1);
    rt_make_hard_real_time();
    hard = rt_is_hard_real_time(t);
    sched_param sp{};
    pthread_getschedparam(pthread_self(), &policy, &sp);
    prio = sp.sched_priority;
    cpu_set_t set;
    CPU_ZERO(&set);
    pthread_getaffinity_np(pthread_self(), sizeof set, &set);
    cpus = CPU_COUNT(&set) == 1 && CPU_ISSET(0, &set) ? 1 : 0;
    rt_make_soft_real_time();  // back to the policy given at init
    pthread_getschedparam(pthread_self(), &policy_soft, &sp);
    rt_task_delete(t);
  }).join();
  EXPECT_EQ(hard, 1);
  EXPECT_EQ(policy, SCHED_FIFO);
  EXPECT_EQ(prio, 99 - 7);  // RTAI 0 is the highest: Linux priority 99 - prio
  EXPECT_EQ(cpus, 1);       // cpus_allowed 0x1: CPU 0 only
  EXPECT_EQ(policy_soft, SCHED_OTHER);
}

// The kernel's view (pthread_getschedparam may answer from glibc's cache; the owner's priority is
// changed by the waiter through the owner's tid).
int linux_priority_now() {
  sched_param sp{};
  sched_getparam(0, &sp);
  return sp.sched_priority;
}

TEST(RtaiPriority, ResourceSemaphoreOwnerInheritsTheWaitersPriority) {
  if (!rtai_test::fifo_permitted())
    GTEST_SKIP() << "SCHED_FIFO is not permitted here (run as root or grant CAP_SYS_NICE / ulimit -r 99)";
  SEM* res = rt_typed_sem_init(nam2num("PIRES"), 1, RES_SEM);
  ASSERT_NE(res, nullptr);
  std::atomic<int> phase{0};
  int before = 0, during = 0, after = 0, high_rc = -1;
  std::thread low([&] {
    rt_task_init_schmod(0, 30, 0, 0, SCHED_FIFO, 0xFF);  // Linux 69
    rt_sem_wait(res);
    before = linux_priority_now();
    phase.store(1);
    while (rt_sem_count(res) != -1) sched_yield();  // the high task is queued on it
    during = linux_priority_now();
    rt_sem_signal(res);
    after = linux_priority_now();
    rt_task_delete(rt_whoami());
  });
  std::thread high([&] {
    rt_task_init_schmod(0, 10, 0, 0, SCHED_FIFO, 0xFF);  // Linux 89
    while (phase.load() == 0) sched_yield();
    high_rc = rt_sem_wait(res);
    rt_sem_signal(res);
    rt_task_delete(rt_whoami());
  });
  low.join();
  high.join();
  EXPECT_EQ(before, 99 - 30);
  EXPECT_EQ(during, 99 - 10);  // inherited while the more urgent task waits
  EXPECT_EQ(after, 99 - 30);   // and given back on release
  EXPECT_GE(high_rc, 0);
  EXPECT_LT(high_rc, RTE_LOWERR);
  rt_sem_delete(res);
}

}  // namespace
