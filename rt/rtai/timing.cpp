// RTAI time, timer and periodic releases. One time base: counts are TSC ticks (ns on the monotonic
// fallback), rt_get_time_ns() is count2nano(rt_get_time()), and every sleep converts its deadline in
// counts relative to "now" read on both clocks, so nano2count(rt_get_time_ns() + x) sleeps x.
// Periodic semantics are RTAI's (base/sched/api.c): rt_task_make_periodic(task, start, period)
// delays the caller until `start`; each rt_task_wait_period() adds one period to the release and
// waits for it (the first returns at start + period), or returns RTE_TMROVRN at once if it passed.
#include <time.h>

#include <cerrno>
#include <optional>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_lxrt.h"

namespace reflex::rtai {
void honour_requests(TaskSlot& me) noexcept;
}

using namespace reflex;
using namespace reflex::rtai;

namespace {

// Park the caller on its own lock until `deadline` (a sleep): 0, or RTE_UNBLKD if a signal or
// rt_task_masked_unblock ended it early.
int sleep_until(TaskSlot& me, TimePoint deadline) noexcept {
  me.self_lock.lock();
  prepare_park(me, WaitKind::sleep, me.index);
  const Wake w = park(me.self_lock, me, deadline, false);
  me.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  me.self_lock.unlock();
  return w == Wake::unblocked ? RTE_UNBLKD : 0;
}

// A thread that is no task sleeps on clock_nanosleep (RTE_UNBLKD on a signal, as for tasks).
int plain_sleep_until(TimePoint deadline) noexcept {
  const auto ns = deadline.time_since_epoch().count();
  const timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  const int rc = ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  return rc == EINTR ? RTE_UNBLKD : 0;
}

int sleep_to(TimePoint deadline) noexcept {
  if (monotonic_now() >= deadline) return RTE_TMROVRN;
  TaskSlot* me = self();
  if (!me) return plain_sleep_until(deadline);
  honour_requests(*me);
  return sleep_until(*me, deadline);
}

}  // namespace

extern "C" {

// ---- timer ----

void rt_set_oneshot_mode(void) {
  if (Registry* r = registry()) r->h->timer_tick_counts.store(0);
}

void rt_set_periodic_mode(void) {
  if (Registry* r = registry()) r->h->timer_tick_counts.store(-1);  // tick fixed by start_rt_timer
}

RTIME start_rt_timer(int period) {
  Clock::resync();  // init path: keep the shared TSC conversion on CLOCK_MONOTONIC
  Registry* r = registry();
  if (!r) return 0;
  r->h->timer_running.store(1);
  if (r->h->timer_tick_counts.load() != 0) {
    const RTIME tick = period > 0 ? period : 1;
    r->h->timer_tick_counts.store(tick);
    return tick;
  }
  return period;
}

void stop_rt_timer(void) {
  if (Registry* r = registry()) r->h->timer_running.store(0);
}

int rt_is_hard_timer_running(void) {
  Registry* r = registry();
  return r && r->h->timer_running.load() ? 1 : 0;
}

int rt_hard_timer_tick(void) {
  Registry* r = registry();
  const long long t = r ? r->h->timer_tick_counts.load() : 0;
  return t > 0 ? static_cast<int>(t) : 0;
}

int rt_hard_timer_tick_cpuid(int /*cpuid*/) { return rt_hard_timer_tick(); }
int rt_hard_timer_tick_count(void) { return rt_hard_timer_tick(); }
int rt_hard_timer_tick_count_cpuid(int /*cpuid*/) { return rt_hard_timer_tick(); }
int rt_get_timer_cpu(void) { return 0; }

// ---- time ----

RTIME nano2count(RTIME ns) { return duration_to_counts(Duration(ns)); }
RTIME count2nano(RTIME counts) { return counts_to_duration(counts).count(); }
RTIME nano2count_cpuid(RTIME ns, unsigned int /*cpuid*/) { return nano2count(ns); }
RTIME count2nano_cpuid(RTIME counts, unsigned int /*cpuid*/) { return count2nano(counts); }
RTIME rt_get_time(void) { return now_counts(); }
RTIME rt_get_tscnt(void) { return now_counts(); }
RTIME rt_get_time_cpuid(unsigned int /*cpuid*/) { return now_counts(); }
RTIME rt_get_time_ns(void) { return count2nano(now_counts()); }
RTIME rt_get_time_ns_cpuid(unsigned int /*cpuid*/) { return rt_get_time_ns(); }
RTIME rt_get_cpu_time_ns(void) { return count2nano(now_counts()); }

RTIME rt_get_real_time_ns(void) {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<RTIME>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

RTIME rt_get_real_time(void) { return nano2count(rt_get_real_time_ns()); }

unsigned int rt_get_cpu_freq(void) {
  Clock::init();
  const auto& c = Clock::calibration();
  return c.source == ClockSource::tsc ? static_cast<unsigned int>(c.tsc_hz) : 1'000'000'000u;
}

void rt_gettimeorig(RTIME time_orig[]) {
  if (!time_orig) return;
  // [0]: counts at the Unix epoch (realtime = counts + [0]); [1]: the same in ns (RTAI's layout).
  const RTIME c = now_counts();
  const RTIME real_ns = rt_get_real_time_ns();
  time_orig[0] = nano2count(real_ns) - c;
  time_orig[1] = real_ns - count2nano(c);
}

int rt_sleep(RTIME delay) { return sleep_to(deadline_after(delay)); }
int rt_sleep_until(RTIME time) { return sleep_to(deadline_at(time)); }

void rt_busy_sleep(int nanosecs) {
  const long long end = now_counts() + duration_to_counts(Duration(nanosecs));
  while (now_counts() < end) {
  }
}

// ---- periodic ----

int rt_task_make_periodic(RT_TASK* task, RTIME start_time, RTIME period) {
  Registry* r = registry();
  TaskSlot* t = task ? task_of(task) : self();
  if (!t || !r) return -EINVAL;
  const long long tick = r->h->timer_tick_counts.load();
  if (tick > 0) {
    const long long rounded = ((period + tick / 2) / tick) * tick;
    period = rounded > 0 ? rounded : tick;
  }
  t->self_lock.lock();
  t->resume_counts = start_time;
  t->period_counts = period;
  t->releases = t->overruns = 0;
  t->periodic = 1;
  t->suspdepth = 0;  // RTAI: making a task periodic resumes it
  if (t != self() && t->parked.load(std::memory_order_acquire) &&
      t->wait_kind == static_cast<std::uint32_t>(WaitKind::suspend))
    grant(*t, Wake::ok);
  t->self_lock.unlock();
  // RTAI delays the task until `start`; the caller making itself periodic blocks here (another
  // task's first rt_task_wait_period releases it at start + period all the same).
  if (t == self() && monotonic_now() < deadline_at(start_time)) sleep_until(*t, deadline_at(start_time));
  return 0;
}

int rt_task_make_periodic_relative_ns(RT_TASK* task, RTIME start_delay, RTIME period) {
  return rt_task_make_periodic(task, now_counts() + nano2count(start_delay), nano2count(period));
}

int rt_task_set_overrun_policy(RT_TASK* task, int policy) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t) return -EINVAL;
  if (policy != RT_OVERRUN_CATCH_UP && policy != RT_OVERRUN_SKIP) return -EINVAL;
  t->overrun_policy = static_cast<std::uint32_t>(policy);
  return 0;
}

int rt_task_wait_period_overruns(unsigned long* overruns_r) {
  TaskSlot* t = self();
  if (overruns_r) *overruns_r = 0;
  if (!t) return RTE_OBJINV;
  honour_requests(*t);
  t->resume_counts += t->period_counts;  // RTAI: the release advances by exactly one period per call
  ++t->releases;
  const long long now = now_counts();
  if (t->period_counts > 0 && t->resume_counts > now) return sleep_until(*t, deadline_at(t->resume_counts));
  // Late: the release has passed. `missed` releases (this one included) are behind us.
  const long long behind = t->period_counts > 0 ? (now - t->resume_counts) / t->period_counts : 0;
  const auto missed = static_cast<unsigned long>(behind + 1);
  if (t->overrun_policy == RT_OVERRUN_SKIP) t->resume_counts += behind * t->period_counts;  // serve the newest
  ++t->overruns;
  if (overruns_r) *overruns_r = missed;
  return RTE_TMROVRN;
}

int rt_task_wait_period(void) { return rt_task_wait_period_overruns(nullptr); }

RTIME next_period(void) {
  TaskSlot* t = self();
  return t ? t->resume_counts + t->period_counts : 0;
}

RTIME rt_task_next_period(void) { return next_period(); }

int rt_set_period(RT_TASK* task, RTIME new_period) {
  TaskSlot* t = task_of(task);
  if (!t) return -EINVAL;
  t->period_counts = new_period;
  return 0;
}

int rt_set_resume_time(RT_TASK* task, RTIME new_resume_time) {
  TaskSlot* t = task_of(task);
  if (!t) return -EINVAL;
  if (!t->periodic) return -ETIME;
  t->resume_counts = new_resume_time - t->period_counts;  // the next wait releases at new_resume_time
  return 0;
}

void rt_get_exectime(RT_TASK* task, RTIME* exectime) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t || !exectime) return;
  const std::int64_t now_cpu = task_cpu_ns(*t);
  const std::int64_t used = (now_cpu >= 0 && t->cpu_at_periodic_ns >= 0) ? now_cpu - t->cpu_at_periodic_ns : 0;
  exectime[0] = nano2count(used);
  exectime[1] = t->periodic_since_counts;
  exectime[2] = now_counts();
}

}  // extern "C"
