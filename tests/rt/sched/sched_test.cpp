// rt/sched, rt/periodic and rt/hygiene: periodic catch-up vs skip on the exact release grid,
// cyclictest-style skip_passed, system inspection, cpu_dma_latency hold, and the unprivileged
// (best-effort vs strict) behaviour in a child without CAP_SYS_NICE.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include "rt/hygiene/hygiene.hpp"
#include "rt/periodic.hpp"
#include "rt/sched.hpp"
#include "tests/rt/sched/drop_privileges.hpp"

using namespace reflex;
using namespace std::chrono_literals;

TEST(RtPeriodic, CatchUpReturnsEveryMissedReleaseInOrder) {
  const Duration period = 1ms;
  const TimePoint first = monotonic_now() - 10 * period - 100us;  // 11 releases already passed
  rt::PeriodicTimer t(first, period, rt::OverrunPolicy::catch_up);
  std::uint64_t prev_missed = UINT64_MAX;
  for (int k = 0; k < 11; ++k) {
    const auto w = t.wait_next();
    EXPECT_EQ(w.release, first + k * period) << k;  // exactly on the grid, one by one
    EXPECT_TRUE(w.late());
    EXPECT_LE(w.missed, prev_missed);               // the backlog shrinks
    prev_missed = w.missed;
  }
  EXPECT_EQ(t.releases(), 11u);
  EXPECT_GE(t.overruns(), 11u);
  const auto w = t.wait_next();                     // the 12th is in the future: a real sleep
  EXPECT_EQ(w.release, first + 11 * period);
  EXPECT_GE(w.woke, w.release);
}

TEST(RtPeriodic, SkipReturnsNewestPassedReleaseAndCountsTheRest) {
  const Duration period = 1ms;
  const TimePoint first = monotonic_now() - 10 * period - 100us;
  rt::PeriodicTimer t(first, period, rt::OverrunPolicy::skip);
  const auto w = t.wait_next();
  EXPECT_GE(w.missed, 11u);
  EXPECT_EQ(w.release, first + static_cast<std::int64_t>(w.missed - 1) * period);
  EXPECT_GT(t.next_release(), w.release);
  EXPECT_EQ(t.releases(), 1u);
}

TEST(RtPeriodic, SkipPassedDropsOnlyPassedReleases) {
  const Duration period = 1ms;
  const TimePoint first = monotonic_now() + 1s;
  rt::PeriodicTimer t(first, period);
  EXPECT_EQ(t.skip_passed(first - 1ns), 0u);
  EXPECT_EQ(t.skip_passed(first + 2 * period + 1ns), 3u);  // first, first+1p, first+2p
  EXPECT_EQ(t.next_release(), first + 3 * period);
  EXPECT_EQ(t.overruns(), 3u);
}

TEST(RtHygiene, InspectMatchesGetrlimit) {
  const auto l = rt::inspect_system();
  rlimit r{};
  ASSERT_EQ(getrlimit(RLIMIT_MEMLOCK, &r), 0);
  EXPECT_EQ(l.memlock_soft, r.rlim_cur);
  ASSERT_EQ(getrlimit(RLIMIT_RTPRIO, &r), 0);
  EXPECT_EQ(l.rtprio_soft, r.rlim_cur);
  EXPECT_NE(l.rt_runtime_us, -2) << "/proc/sys/kernel/sched_rt_runtime_us unreadable";
  EXPECT_EQ(l.fifo_allowed(50), l.cap_sys_nice || l.rtprio_soft == RLIM_INFINITY || l.rtprio_soft >= 50);
}

TEST(RtHygiene, HoldsCpuDmaLatencyAtZeroWhileAlive) {
  auto h = rt::DmaLatencyHold::acquire();
  if (!h) GTEST_SKIP() << h.error().message;
  EXPECT_TRUE(h->held());
  const auto v = rt::read_dma_latency();
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->count(), 0);  // the effective value is the minimum of all requests: ours is 0
}

TEST(RtHygiene, ReportNamesEveryDegradedItem) {
  rt::HygieneReport rep;
  rep.status.warnings.push_back("sched_setscheduler(SCHED_FIFO, 80): EPERM");
  EXPECT_TRUE(rep.best_effort());
  EXPECT_NE(rep.to_text().find("BEST-EFFORT"), std::string::npos);
  EXPECT_TRUE(rep.to_json()["best_effort"].get<bool>());
}

TEST(RtUnprivileged, BestEffortNamesTheFixAndStrictFails) {
  const auto r = rt_testing::run_unprivileged([] {
    std::string out;
    rt::RtSetup s;
    s.priority = 50;
    s.lock_memory = true;
    auto lax = rt::apply(s);
    out += lax ? std::string("lax:ok best_effort=") + (lax->best_effort() ? "1" : "0") + " fifo=" + (lax->fifo ? "1" : "0") + "\n"
               : "lax:error\n";
    if (lax)
      for (const auto& w : lax->warnings) out += "warning: " + w + "\n";
    s.strict = true;
    auto strict = rt::apply(s);
    out += strict ? std::string("strict:ok\n") : "strict:error " + strict.error().message + "\n";
    rt::HygieneOptions ho;
    ho.setup.priority = 50;
    ho.strict = true;
    auto hy = rt::Hygiene::enter(ho);
    out += hy ? std::string("hygiene-strict:ok\n") : "hygiene-strict:error " + hy.error().message + "\n";
    ho.strict = false;
    auto hy2 = rt::Hygiene::enter(ho);
    out += hy2 ? std::string("hygiene-lax:ok best_effort=") + (hy2->report().best_effort() ? "1" : "0") + "\n" +
                     hy2->report().to_text()
               : "hygiene-lax:error\n";
    return out;
  });
  ASSERT_EQ(r.exit_code, 0) << "could not drop privileges in the child";
  const auto& o = r.output;
  EXPECT_NE(o.find("lax:ok best_effort=1 fifo=0"), std::string::npos) << o;
  EXPECT_NE(o.find("CAP_SYS_NICE"), std::string::npos) << o;      // the fix is named
  EXPECT_NE(o.find("LimitMEMLOCK"), std::string::npos) << o;
  EXPECT_NE(o.find("strict:error"), std::string::npos) << o;
  EXPECT_NE(o.find("hygiene-strict:error"), std::string::npos) << o;
  EXPECT_NE(o.find("hygiene-lax:ok best_effort=1"), std::string::npos) << o;
  EXPECT_NE(o.find("# rt: BEST-EFFORT"), std::string::npos) << o;
}
