// RTAI tasks, timer, time and periodic releases over reflex::rt (SCHED_FIFO, affinity, mlockall,
// PeriodicTimer), plus the named-object lookup. See include/rtai_sched.h and rtai_lxrt.h.
#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cstddef>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "rt/periodic.hpp"
#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_lxrt.h"
#include "rt/rtai/include/rtai_mbx.h"
#include "rt/rtai/include/rtai_sem.h"
#include "rt/sched.hpp"
#include "shared/shm_region.hpp"

namespace reflex::rtai {

void set_self(TaskSlot* t) noexcept;

namespace {

int linux_prio(int rtai_prio) noexcept {
  const int p = 99 - rtai_prio;
  return p < 1 ? 1 : (p > 99 ? 99 : p);
}

bool name_taken(Layout& l, std::uint64_t name) noexcept {
  for (auto& t : l.tasks)
    if (t.state.load(std::memory_order_relaxed) == 1 && t.name == name) return true;
  for (auto& s : l.sems)
    if (s.state.load(std::memory_order_relaxed) == 1 && s.name == name) return true;
  for (auto& m : l.mbx)
    if (m.state.load(std::memory_order_relaxed) == 1 && m.name == name) return true;
  for (auto& s : l.shm)
    if (s.state.load(std::memory_order_relaxed) == 1 && s.name == name) return true;
  return false;
}

// A slot whose process is gone is free again (its thread cannot be waiting on anything).
bool reclaimable(const TaskSlot& t) noexcept {
  if (t.state.load(std::memory_order_relaxed) == 0) return true;
  return !shm::process_alive(t.pid, t.starttime);
}

TaskSlot* make_task(Layout& l, std::uint64_t name, int prio, int policy, std::uint32_t cpus, bool implicit) {
  l.header.registry_lock.lock();
  if (name == 0) name = MAX_NAM2NUM + l.header.anon_names.fetch_add(1);
  TaskSlot* slot = nullptr;
  for (auto& t : l.tasks) {  // stale tasks of dead processes free their names first
    if (t.state.load(std::memory_order_relaxed) == 1 && reclaimable(t)) t.state.store(0, std::memory_order_release);
  }
  if (!name_taken(l, name)) {
    for (auto& t : l.tasks) {
      if (t.state.load(std::memory_order_relaxed) == 0) {
        slot = &t;
        break;
      }
    }
  }
  if (slot) {
    TaskSlot& t = *slot;
    const std::uint32_t idx = t.index;
    const std::uint32_t seq = t.wake_seq.load();
    std::memset(static_cast<void*>(&t.name), 0, sizeof(TaskSlot) - offsetof(TaskSlot, name));
    t.index = idx;
    t.wake_seq.store(seq);
    t.name = name;
    t.pid = ::getpid();
    t.tid = static_cast<std::int32_t>(::syscall(SYS_gettid));
    t.starttime = shm::process_starttime(t.pid);
    t.base_prio = t.prio = prio;
    t.policy = policy;
    t.cpus = cpus;
    t.implicit = implicit ? 1 : 0;
    t.next = kNone;
    t.senders_head = kNone;
    t.recv_filter = kNone;
    t.send_to = kNone;
    t.state.store(1, std::memory_order_release);
  }
  l.header.registry_lock.unlock();
  return slot;
}

std::vector<int> cpus_of_mask(std::uint32_t mask) {
  std::vector<int> cpus;
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  for (int c = 0; c < 32 && c < n; ++c)
    if (mask & (1u << c)) cpus.push_back(c);
  return cpus;
}

// Apply policy/priority/affinity (and memory locking) to the calling thread, best-effort.
bool apply_sched(TaskSlot& t, int policy, bool lock_mem) {
  bool ok = true;
  const bool strict = strict_mode();
  if (lock_mem) {
    if (auto r = rt::lock_memory(); !r) {
      warn_once("mlockall", r.error().message.c_str());
      ok = false;
    }
  }
  auto cpus = cpus_of_mask(t.cpus);
  if (!cpus.empty()) {
    if (auto r = rt::pin_to_cpus(cpus); !r) {
      warn_once("affinity", r.error().message.c_str());
      ok = false;
    }
  } else {
    warn_once("cpumask", "cpus_allowed names no online CPU; affinity left unchanged");
  }
  if (policy == SCHED_FIFO || policy == SCHED_RR) {
    sched_param sp{};
    sp.sched_priority = linux_prio(t.prio);
    const int rc = pthread_setschedparam(pthread_self(), policy, &sp);
    if (rc != 0) {
      const std::string m = rc == EPERM ? rt::privilege_hint("sched_setscheduler(" + std::string(policy == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_RR") +
                                                              ", " + std::to_string(sp.sched_priority) + ")")
                                        : std::string("pthread_setschedparam: ") + std::strerror(rc);
      warn_once(rc == EPERM ? "fifo-eperm" : "fifo", (m + (strict ? "" : " (continuing best-effort; REFLEX_RT_STRICT=1 makes this fatal)")).c_str());
      ok = false;
    }
  } else {
    (void)rt::set_normal();
  }
  (void)strict;
  return ok;
}

}  // namespace

TaskSlot* self_or_implicit() noexcept {
  if (TaskSlot* t = self()) return t;
  Layout* l = layout();
  if (!l) return nullptr;
  // An implicit task queues with the thread's Linux priority translated to RTAI's scale.
  // Ask the kernel (pthread_getschedparam may answer from glibc's cache).
  const int policy = ::sched_getscheduler(0);
  sched_param sp{};
  ::sched_getparam(0, &sp);
  const int prio = (policy == SCHED_FIFO || policy == SCHED_RR) ? 99 - sp.sched_priority : RT_SCHED_LINUX_PRIORITY;
  TaskSlot* t = nullptr;
  try {
    t = make_task(*l, 0, prio, policy, 0, true);
  } catch (...) {
  }
  if (t) {
    set_self(t);
    // The slot goes when the thread ends (a std::thread, a pthread or the process).
    static thread_local struct Reaper {
      TaskSlot* t = nullptr;
      ~Reaper() {
        if (t && t->pid == ::getpid() && t->tid == static_cast<std::int32_t>(::syscall(SYS_gettid)) && t->implicit &&
            t->state.load() == 1)
          rt_task_delete(reinterpret_cast<RT_TASK*>(t));
      }
    } reaper;
    reaper.t = t;
  } else {
    warn_once("tasks-full", "no free task slot for an implicit task (64 tasks in use?)");
  }
  return t;
}

}  // namespace reflex::rtai

using namespace reflex;
using namespace reflex::rtai;

namespace {
RT_TASK* handle(TaskSlot* t) { return reinterpret_cast<RT_TASK*>(t); }
}  // namespace

extern "C" {

RT_TASK* rt_task_init_schmod(unsigned long name, int priority, int /*stack_size*/, int /*max_msg_size*/, int policy,
                             int cpus_allowed) {
  Layout* l = layout();
  if (!l) return nullptr;
  if (TaskSlot* old = self(); old && old->implicit) rt_task_delete(handle(old));  // made real now
  if (self()) {
    warn_once("twice", "rt_task_init*: this thread is already a task (rt_task_delete it first)");
    return nullptr;
  }
  if (priority < 0) priority = 0;
  if (policy != SCHED_FIFO && policy != SCHED_RR && policy != SCHED_OTHER) policy = SCHED_FIFO;
  TaskSlot* t = make_task(*l, name, priority, policy, static_cast<std::uint32_t>(cpus_allowed), false);
  if (!t) return nullptr;
  set_self(t);
  const bool ok = apply_sched(*t, policy, true);
  if (!ok && strict_mode()) {
    std::fprintf(stderr, "reflex-rtai: rt_task_init_schmod fails: REFLEX_RT_STRICT=1 and the RT set-up was refused\n");
    rt_task_delete(handle(t));
    return nullptr;
  }
  return handle(t);
}

RT_TASK* rt_task_init(unsigned long name, int priority, int stack_size, int max_msg_size) {
  return rt_task_init_schmod(name, priority, stack_size, max_msg_size, SCHED_FIFO, 0xFF);
}

int rt_task_delete(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  Layout* l = layout();
  if (!t || !l) return RTE_OBJINV;
  // Senders blocked on it get an error; a receive or send it was blocked in can no longer complete.
  l->header.msg_lock.lock();
  while (TaskSlot* s = pop(*l, t->senders_head)) {
    s->msg_state = 0;
    grant(*s, Wake::removed);
  }
  for (auto& s : l->tasks) {
    if (s.state.load() == 1 && s.msg_state == 2 && s.send_to == t->index) {
      s.msg_state = 0;
      grant(s, Wake::removed);
    }
  }
  l->header.msg_lock.unlock();
  const bool mine = (t == self());
  l->header.registry_lock.lock();
  t->state.store(0, std::memory_order_release);
  l->header.registry_lock.unlock();
  if (mine) {
    if (t->hard) (void)rt::set_normal();
    set_self(nullptr);
  }
  return 0;
}

RT_TASK* rt_whoami(void) { return handle(self()); }
RT_TASK* rt_buddy(void) { return handle(self()); }

int rt_get_prio(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  return t ? t->base_prio : RTE_OBJINV;
}

int rt_change_prio(RT_TASK* task, int priority) {
  TaskSlot* t = task_of(task);
  if (!t) return RTE_OBJINV;
  const int old = t->base_prio;
  t->base_prio = t->prio = priority < 0 ? 0 : priority;
  if (t->policy != SCHED_OTHER || t->hard) {
    sched_param sp{};
    sp.sched_priority = linux_prio(t->prio);
    ::sched_setscheduler(t->tid, t->hard ? SCHED_FIFO : t->policy, &sp);  // tid works across processes
  }
  return old;
}

void rt_task_yield(void) { ::sched_yield(); }
int rt_task_yield_cpu(void) { return ::sched_yield(); }

void rt_make_hard_real_time(void) {
  TaskSlot* t = self();
  if (!t) {
    warn_once("hard-notask", "rt_make_hard_real_time: the calling thread is no task (call rt_task_init_schmod first)");
    return;
  }
  const bool ok = apply_sched(*t, SCHED_FIFO, true);
  if (ok) rt::prefault_stack(64 * 1024);
  if (!ok && strict_mode()) {
    std::fprintf(stderr, "reflex-rtai: rt_make_hard_real_time: REFLEX_RT_STRICT=1 and hard real time was refused; exiting\n");
    std::exit(EXIT_FAILURE);
  }
  t->hard = ok ? 1u : 0u;
}

void rt_make_soft_real_time(void) {
  TaskSlot* t = self();
  if (!t) return;
  if (t->hard) apply_sched(*t, t->policy, false);
  t->hard = 0;
}

int rt_is_hard_real_time(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  return t && t->hard ? 1 : 0;
}

void rt_allow_nonroot_hrt(void) {}

// ---- timer and time ----

void rt_set_oneshot_mode(void) {
  if (Layout* l = layout()) l->header.timer_tick_counts.store(0);
}

void rt_set_periodic_mode(void) {
  if (Layout* l = layout()) l->header.timer_tick_counts.store(-1);  // tick fixed by start_rt_timer
}

RTIME start_rt_timer(int period) {
  Clock::resync();  // init path: bring Clock onto CLOCK_MONOTONIC, which the task sleeps use
  Layout* l = layout();
  if (!l) return 0;
  l->header.timer_running.store(1);
  if (l->header.timer_tick_counts.load() != 0) {
    const RTIME tick = period > 0 ? period : 1;
    l->header.timer_tick_counts.store(tick);
    return tick;
  }
  return period;
}

void stop_rt_timer(void) {
  if (Layout* l = layout()) l->header.timer_running.store(0);
}

int rt_is_hard_timer_running(void) {
  Layout* l = layout();
  return l && l->header.timer_running.load() ? 1 : 0;
}

RTIME nano2count(RTIME ns) { return duration_to_counts(Duration(ns)); }
RTIME count2nano(RTIME counts) { return counts_to_duration(counts).count(); }
RTIME rt_get_time(void) { return static_cast<RTIME>(Tsc::read().count); }
RTIME rt_get_time_ns(void) { return Clock::now().time_since_epoch().count(); }
RTIME rt_get_cpu_time_ns(void) { return Clock::now().time_since_epoch().count(); }
RTIME rt_get_real_time(void) { return nano2count(rt_get_real_time_ns()); }
RTIME rt_get_real_time_ns(void) {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<RTIME>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int rt_sleep(RTIME delay) {
  rt::sleep_until(Clock::now() + counts_to_duration(delay));
  return 0;
}

int rt_sleep_until(RTIME time) {
  rt::sleep_until(counts_to_time(time));
  return 0;
}

void rt_busy_sleep(int nanosecs) {
  const TimePoint end = Clock::now() + Duration(nanosecs);
  while (Clock::now() < end) {
  }
}

// ---- periodic ----

int rt_task_make_periodic(RT_TASK* task, RTIME start_time, RTIME period) {
  Clock::resync();  // releases are kept in counts (Clock) but slept on CLOCK_MONOTONIC
  TaskSlot* t = task_of(task);
  Layout* l = layout();
  if (!t || !l) return RTE_OBJINV;
  if (period <= 0) return -EINVAL;
  const long long tick = l->header.timer_tick_counts.load();
  if (tick > 0) period = ((period + tick / 2) / tick) * tick > 0 ? ((period + tick / 2) / tick) * tick : tick;
  t->period_counts = period;
  t->start_counts = start_time;
  t->release_index = 0;
  t->releases = t->overruns = 0;
  t->periodic_since = Clock::now();
  t->cpu_at_periodic_ns = task_cpu_ns(*t);
  t->periodic = 1;
  return 0;
}

int rt_task_make_periodic_relative_ns(RT_TASK* task, RTIME start_delay, RTIME period) {
  return rt_task_make_periodic(task, time_to_counts(Clock::now() + Duration(start_delay)), nano2count(period));
}

int rt_task_set_overrun_policy(RT_TASK* task, int policy) {
  TaskSlot* t = task_of(task);
  if (!t) return RTE_OBJINV;
  if (policy != RT_OVERRUN_CATCH_UP && policy != RT_OVERRUN_SKIP) return -EINVAL;
  t->overrun_policy = static_cast<std::uint32_t>(policy);
  return 0;
}

int rt_task_wait_period_overruns(unsigned long* overruns_r) {
  TaskSlot* t = self();
  if (!t || !t->periodic) {
    if (overruns_r) *overruns_r = 0;
    return RTE_OBJINV;
  }
  // PeriodicTimer decides sleep / late / catch-up / skip; the release itself is kept in counts so
  // that it advances by exactly `period` counts per release, with no ns rounding drift.
  const bool skip = t->overrun_policy == RT_OVERRUN_SKIP;
  const long long next = t->start_counts + static_cast<long long>(t->release_index) * t->period_counts;
  rt::PeriodicTimer timer(counts_to_time(next), counts_to_duration(t->period_counts),
                          skip ? rt::OverrunPolicy::skip : rt::OverrunPolicy::catch_up);
  const rt::WaitResult r = timer.wait_next();
  t->release_index += (skip && r.late()) ? r.missed : 1;  // skip serves the newest passed release
  ++t->releases;
  if (r.late()) ++t->overruns;
  if (overruns_r) *overruns_r = static_cast<unsigned long>(r.missed);
  return r.late() ? RTE_TMROVRN : 0;
}

int rt_task_wait_period(void) { return rt_task_wait_period_overruns(nullptr); }

RTIME next_period(void) {
  TaskSlot* t = self();
  return t && t->periodic ? t->start_counts + static_cast<long long>(t->release_index) * t->period_counts : 0;
}

void rt_get_exectime(RT_TASK* task, RTIME* exectime) {
  TaskSlot* t = task_of(task);
  if (!t || !exectime) return;
  if (!t->periodic) {
    exectime[0] = exectime[1] = 0;
    exectime[2] = rt_get_time();
    return;
  }
  const std::int64_t now_cpu = task_cpu_ns(*t);
  const std::int64_t used = (now_cpu >= 0 && t->cpu_at_periodic_ns >= 0) ? now_cpu - t->cpu_at_periodic_ns : 0;
  exectime[0] = nano2count(used);
  exectime[1] = time_to_counts(t->periodic_since);
  exectime[2] = rt_get_time();
}

// ---- needs a kernel ----

static int no_kernel(const char* what) {
  std::string m = std::string(what) +
                  " needs a kernel RTAI (interrupt handlers run in kernel space); reflex's user-space RTAI returns "
                  "REFLEX_RTAI_ENOSYS (-ENOSYS). Handle the device from a thread (e.g. poll/read on its fd).";
  warn_once(what, m.c_str());
  return REFLEX_RTAI_ENOSYS;
}

int rt_request_irq(unsigned, int (*)(unsigned, void*), void*, int) { return no_kernel("rt_request_irq"); }
int rt_release_irq(unsigned) { return no_kernel("rt_release_irq"); }
int rt_irq_wait(unsigned) { return no_kernel("rt_irq_wait"); }
int rt_request_irq_task(unsigned, void*, int, int) { return no_kernel("rt_request_irq_task"); }

// ---- registry lookup ----

void* rt_get_adr(unsigned long name) {
  Layout* l = layout();
  if (!l) return nullptr;
  void* found = nullptr;
  l->header.registry_lock.lock();
  for (auto& t : l->tasks)
    if (!found && t.state.load() == 1 && t.name == name && !reclaimable(t)) found = &t;
  for (auto& s : l->sems)
    if (!found && s.state.load() == 1 && s.name == name) found = &s;
  for (auto& m : l->mbx)
    if (!found && m.state.load() == 1 && m.name == name) found = &m;
  l->header.registry_lock.unlock();
  if (!found) {
    for (auto& s : l->shm)
      if (s.state.load() == 1 && s.name == name) {
        // shm is mapped per process: the address is this process's mapping (mapping it if needed)
        return shm_map_existing(name);
      }
  }
  return found;
}

unsigned long rt_get_name(void* adr) {
  Layout* l = layout();
  if (!l) return 0;
  if (!adr) return MAX_NAM2NUM + l->header.anon_names.fetch_add(1);
  if (TaskSlot* t = task_of(adr)) return t->name;
  if (SemObj* s = sem_of(adr); s && s->state.load() == 1) return s->name;
  if (MbxObj* m = mbx_of(adr); m && m->state.load() == 1) return m->name;
  return shm_name_of(adr);
}

}  // extern "C"
