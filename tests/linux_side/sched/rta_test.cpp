// The response-time analysis against task sets whose answers are known: textbook examples worked
// by hand in the comments, a set where offsets lower the bound, release jitter, an unschedulable
// set, and random sets checked against the simulated schedule over their hyperperiod.
#include "linux_side/sched/rta.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace reflex;
using namespace reflex::sched;
using std::chrono::microseconds;
using std::chrono::milliseconds;

namespace {

TaskModel task(const char* name, int prio, Duration period, Duration wcet, Duration offset = {}, int transaction = -1) {
  TaskModel t;
  t.name = name;
  t.priority = prio;
  t.period = period;
  t.wcet = wcet;
  t.offset = offset;
  t.transaction = transaction;
  return t;
}

const TaskResult& find(const Analysis& a, const std::string& name) {
  for (const auto& t : a.tasks)
    if (t.name == name) return t;
  throw std::runtime_error("no task " + name);
}

}  // namespace

// T = (4, 6, 12), C = (1, 2, 3), rate-monotonic priorities, D = T. By hand:
// R1 = 1. R2 = 2 + ceil(w/4)*1: w = 3 -> 2 + 1 = 3. R3 = 3 + ceil(w/4) + 2 ceil(w/6):
// w = 6 -> 3+2+2 = 7 -> 3+2+4 = 9 -> 3+3+4 = 10 -> 3+3+4 = 10. So R = (1, 3, 10), all meet.
TEST(Rta, RateMonotonicThreeTasks) {
  const auto a = analyse({task("t1", 3, milliseconds(4), milliseconds(1)), task("t2", 2, milliseconds(6), milliseconds(2)),
                          task("t3", 1, milliseconds(12), milliseconds(3))});
  ASSERT_EQ(a.tasks.size(), 3u);
  EXPECT_EQ(find(a, "t1").response, milliseconds(1));
  EXPECT_EQ(find(a, "t2").response, milliseconds(3));
  EXPECT_EQ(find(a, "t3").response, milliseconds(10));
  EXPECT_TRUE(a.schedulable());
  EXPECT_EQ(find(a, "t3").worst_interferer, "t2");  // 2 jobs x 2 = 4 against t1's 3 x 1
  EXPECT_EQ(find(a, "t3").interference, milliseconds(4));
  ASSERT_EQ(a.cpus.size(), 1u);
  EXPECT_NEAR(a.cpus[0].utilisation, 1.0 / 4 + 2.0 / 6 + 3.0 / 12, 1e-9);
}

// Liu, Real-Time Systems (2000), time-demand analysis example: T1 = (3, 1), T2 = (5, 1.5),
// T3 = (7, 1.25), T4 = (9, 0.5) as (period, execution). By hand: R1 = 1; R2 = 1.5 + 1 = 2.5;
// R3: t = 3.75 -> 1.25 + 2*1 + 1*1.5 = 4.75 (fixed). R4: t = 4.25 -> 0.5+2+1.5+1.25 = 5.25 ->
// 0.5+2+3+1.25 = 6.75 -> 0.5+3+3+1.25 = 7.75 -> 0.5+3+3+2.5 = 9 -> 9. R = (1, 2.5, 4.75, 9): T4 just meets.
TEST(Rta, LiuTimeDemandExample) {
  const auto a = analyse({task("T1", 4, milliseconds(3), microseconds(1000)), task("T2", 3, milliseconds(5), microseconds(1500)),
                          task("T3", 2, milliseconds(7), microseconds(1250)), task("T4", 1, milliseconds(9), microseconds(500))});
  EXPECT_EQ(find(a, "T2").response, microseconds(2500));
  EXPECT_EQ(find(a, "T3").response, microseconds(4750));
  EXPECT_EQ(find(a, "T4").response, milliseconds(9));
  EXPECT_TRUE(find(a, "T4").meets);
}

// Two tasks of one transaction (one camera): A (C 4, T 10, offset 0) above B (C 4, T 10, offset 4).
// Released together B would wait for A: R_B = 8. With the offsets B arrives when A is done: 4.
// In two transactions (no known phase) the offsets say nothing: 8 again.
TEST(Rta, OffsetsLowerTheBound) {
  auto a = analyse({task("A", 2, milliseconds(10), milliseconds(4), {}, 0), task("B", 1, milliseconds(10), milliseconds(4), milliseconds(4), 0)});
  EXPECT_EQ(find(a, "B").response, milliseconds(4));
  EXPECT_EQ(find(a, "B").without_offsets, milliseconds(8));
  EXPECT_TRUE(find(a, "B").offsets_used);
  a = analyse({task("A", 2, milliseconds(10), milliseconds(4), {}, 0), task("B", 1, milliseconds(10), milliseconds(4), milliseconds(4), 1)});
  EXPECT_EQ(find(a, "B").response, milliseconds(8));
  EXPECT_FALSE(find(a, "B").offsets_used);
}

// The paper's kind of table on one CPU, one camera: a 50 ms frame task (C 20) above two 100 ms
// trackers (C 20 each; the second must be done 50 ms after its release). Released together the
// second waits for two frames and the first: w = 20 -> 20+20+20 = 60 -> 20+40+20 = 80 > 50: it
// misses. De-phased by one frame (offset 50 ms) it runs after that frame's task: 20 + 20 = 40.
TEST(Rta, DePhasingMakesAMissMeetItsDeadline) {
  const Duration f = milliseconds(50), p = milliseconds(100);
  std::vector<TaskModel> together{task("frame", 5, f, milliseconds(20), {}, 0), task("a", 3, p, milliseconds(20), {}, 0),
                                  task("c", 1, p, milliseconds(20), {}, 0)};
  together[2].deadline = milliseconds(50);
  const auto before = analyse(together);
  EXPECT_EQ(find(before, "c").response, milliseconds(80));
  EXPECT_FALSE(find(before, "c").meets);
  auto phased = together;
  phased[2].offset = f;
  const auto after = analyse(phased);
  EXPECT_TRUE(after.schedulable()) << describe(after);
  EXPECT_EQ(find(after, "c").response, milliseconds(40));
  EXPECT_EQ(find(after, "c").without_offsets, milliseconds(80));
  // the bound is the schedule's worst case here (one transaction, no jitter): check by simulating
  const auto sim = simulate(phased, 2 * hyperperiod(phased));
  EXPECT_EQ(find(after, "c").response, sim.worst_response[2]);
  EXPECT_EQ(find(after, "a").response, sim.worst_response[1]);
}

// Release jitter (Tindell): t1 (C 1, T 4, J 2) above t2 (C 2, T 6). w = 2 -> 2 + ceil((2+2)/4) = 3
// -> 2 + ceil(5/4) = 4 -> 2 + ceil(6/4) = 4: R2 = 4 (3 without the jitter); R1 = J + C = 3.
TEST(Rta, ReleaseJitter) {
  auto t1 = task("t1", 2, milliseconds(4), milliseconds(1));
  t1.jitter = milliseconds(2);
  const auto a = analyse({t1, task("t2", 1, milliseconds(6), milliseconds(2))});
  EXPECT_EQ(find(a, "t1").response, milliseconds(3));
  EXPECT_EQ(find(a, "t2").response, milliseconds(4));
}

// Unschedulable: t1 (C 2, T 4) above t2 (C 3, T 6), U = 1: w = 3 -> 3+2 = 5 -> 3+4 = 7 -> 7 > 6.
// Overloaded (U > 1): the response diverges.
TEST(Rta, UnschedulableSetsAreReported) {
  auto a = analyse({task("t1", 2, milliseconds(4), milliseconds(2)), task("t2", 1, milliseconds(6), milliseconds(3))});
  EXPECT_EQ(find(a, "t2").response, milliseconds(7));
  EXPECT_FALSE(find(a, "t2").meets);
  EXPECT_FALSE(a.schedulable());
  EXPECT_EQ(find(a, "t2").worst_interferer, "t1");
  EXPECT_NE(describe(a).find("MISSES"), std::string::npos);
  a = analyse({task("t1", 2, milliseconds(4), milliseconds(3)), task("t2", 1, milliseconds(6), milliseconds(3), {}, 0)});
  EXPECT_EQ(find(a, "t2").response, Duration::max());
  EXPECT_NE(describe(a).find("unbounded"), std::string::npos);
}

// Tasks on other CPUs do not interfere; equal priorities interfere both ways.
TEST(Rta, CpusAndEqualPriorities) {
  auto b = task("b", 2, milliseconds(10), milliseconds(3));
  b.cpu = 1;
  const auto a = analyse({task("a", 2, milliseconds(10), milliseconds(3)), b, task("c", 2, milliseconds(10), milliseconds(2))});
  EXPECT_EQ(find(a, "a").response, milliseconds(5));
  EXPECT_EQ(find(a, "c").response, milliseconds(5));
  EXPECT_EQ(find(a, "b").response, milliseconds(3));
  EXPECT_EQ(a.cpus.size(), 2u);
}

// Random harmonic sets of one transaction with offsets: the bound is never below the worst
// response of the simulated schedule (which, from time 0 over two hyperperiods, is exact for
// these sets), and never above the bound without offsets.
TEST(Rta, OffsetBoundIsSafeAgainstTheSchedule) {
  std::mt19937 rng(16);
  int tighter = 0;
  for (int set = 0; set < 200; ++set) {
    std::vector<TaskModel> ts;
    const int n = 2 + static_cast<int>(rng() % 4);
    for (int i = 0; i < n; ++i) {
      const Duration period = milliseconds(10 << (rng() % 3));
      const Duration offset = milliseconds(10) * static_cast<int>(rng() % static_cast<unsigned>(period / milliseconds(10)));
      ts.push_back(task("", n - i, period, microseconds(500 + rng() % 2500), offset, 0));
      ts.back().name = "t" + std::to_string(i);
    }
    const auto a = analyse(ts);
    const auto sim = simulate(ts, 2 * hyperperiod(ts) + milliseconds(40));
    for (std::size_t i = 0; i < ts.size(); ++i) {
      const auto& r = find(a, ts[i].name);
      ASSERT_GE(r.response, sim.worst_response[i]) << "set " << set << " task " << i << "\n" << describe(a);
      ASSERT_LE(r.response, r.without_offsets);
      tighter += r.response < r.without_offsets;
    }
  }
  EXPECT_GT(tighter, 0);
}

// The simulated schedule: preemption and the timeline's segments.
TEST(Rta, SimulationPreempts) {
  const std::vector<TaskModel> ts{task("hi", 2, milliseconds(4), milliseconds(1), milliseconds(1)),
                                  task("lo", 1, milliseconds(8), milliseconds(3))};
  const auto s = simulate(ts, milliseconds(8));
  // lo runs 0-1, hi 1-2, lo 2-4, hi 5-6
  ASSERT_EQ(s.segments.size(), 4u);
  EXPECT_EQ(s.segments[0].task, 1u);
  EXPECT_EQ(s.segments[1].task, 0u);
  EXPECT_EQ(s.segments[1].start, milliseconds(1));
  EXPECT_EQ(s.segments[2].end, milliseconds(4));
  EXPECT_EQ(s.worst_response[1], milliseconds(4));
  EXPECT_EQ(s.worst_response[0], milliseconds(1));
}
