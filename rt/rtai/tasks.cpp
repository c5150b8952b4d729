// RTAI tasks over Linux threads: creation (a thread becomes a task), deletion, priorities, hard/soft
// mode (SCHED_FIFO, affinity, mlockall, pre-faulted stack), suspension, RTAI's thread helpers.
// See include/rtai_lxrt.h. Semantics and return codes follow RTAI's base/sched (api.c, sys.c).
#include <pthread.h>
#include <sched.h>
#include <sys/io.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_lxrt.h"
#include "rt/sched.hpp"
#include "shared/shm_region.hpp"

namespace reflex::rtai {

namespace {

void reset_task(TaskSlot& t, std::uint64_t name, int prio, int policy, std::uint32_t cpus, bool implicit, int max_msg) {
  t.name = name;
  t.pid = my_pid();
  t.tid = static_cast<std::int32_t>(::syscall(SYS_gettid));
  t.starttime = my_starttime();
  t.base_prio = t.prio = prio;
  t.policy = policy;
  t.cpus = cpus;
  t.hard = 0;
  t.implicit = implicit ? 1 : 0;
  t.usp_flags = t.usp_flags_mask = 0;
  t.max_msg_size = max_msg;
  t.granted.store(0, std::memory_order_relaxed);
  t.parked.store(0, std::memory_order_relaxed);
  t.unblock_req.store(0, std::memory_order_relaxed);
  t.wake_result = 0;
  t.next = kNone;
  t.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  t.wait_obj = kNone;
  t.suspdepth = 0;
  t.periodic = 0;
  t.overrun_policy = RT_OVERRUN_CATCH_UP;
  t.resume_counts = t.period_counts = 0;
  t.releases = t.overruns = 0;
  t.periodic_since_counts = static_cast<std::int64_t>(Tsc::read().count);  // RTAI: exectime from the task's start
  t.cpu_at_periodic_ns = -1;  // set by the task's thread once it is the task
  t.senders_head = kNone;
  t.recv_waiting = 0;
  t.recv_filter = kNone;
  t.recv_from = kNone;
  t.recv_msg = t.send_msg = 0;
  t.send_rpc = t.msg_state = 0;
  t.send_to = kNone;
  t.x_kind = 0;
  t.reply = 0;
  t.x_sbuf = t.x_rbuf = 0;
  t.x_ssize = t.x_rsize = t.x_staged = 0;
  t.x_reply_len = -1;
}

// Claim a free slot for the calling thread (registry_lock held): its life mutex becomes ours.
TaskSlot* claim_slot(Registry& r) noexcept {
  for (std::uint32_t i = 0; i < r.lim.tasks; ++i) {
    TaskSlot& t = r.tasks[i];
    if (t.state.load(std::memory_order_relaxed) != 0) continue;
    const int rc = pthread_mutex_trylock(&t.life.m);
    if (rc == EOWNERDEAD) pthread_mutex_consistent(&t.life.m);  // a thread died while deleting itself
    if (rc == 0 || rc == EOWNERDEAD) return &t;
  }
  return nullptr;
}

TaskSlot* make_task(Registry& r, std::uint64_t name, int prio, int policy, std::uint32_t cpus, bool implicit,
                    int max_msg) {
  if (name != 0) free_dead_holder(r, name);
  for (int attempt = 0; attempt < 2; ++attempt) {
    r.h->registry_lock.lock();
    if (name == 0) name = MAX_NAM2NUM + r.h->anon_names.fetch_add(1);
    if (name_in_use(r, name)) {
      r.h->registry_lock.unlock();
      return nullptr;
    }
    TaskSlot* slot = claim_slot(r);
    if (slot) {
      reset_task(*slot, name, prio, policy, cpus, implicit, max_msg);
      slot->state.store(1, std::memory_order_release);
    }
    r.h->registry_lock.unlock();
    if (slot) return slot;
    reap(r);  // full: tasks of dead threads may be holding slots
  }
  warn_once("tasks-full", "rt_task_init: every task slot is in use (REFLEX_RTAI_MAX_TASKS raises the limit)");
  return nullptr;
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
  } else if (t.cpus != 0) {
    warn_once("cpumask", "cpus_allowed names no online CPU; affinity left unchanged");
  }
  if (policy == SCHED_FIFO || policy == SCHED_RR) {
    sched_param sp{};
    sp.sched_priority = linux_prio(t.prio);
    const int rc = pthread_setschedparam(pthread_self(), policy, &sp);
    if (rc != 0) {
      const std::string what = std::string("sched_setscheduler(") + (policy == SCHED_FIFO ? "SCHED_FIFO" : "SCHED_RR") +
                               ", " + std::to_string(sp.sched_priority) + ")";
      const std::string m = rc == EPERM ? rt::privilege_hint(what) : "pthread_setschedparam: " + std::string(std::strerror(rc));
      warn_once(rc == EPERM ? "fifo-eperm" : "fifo",
                (m + (strict_mode() ? "" : " (continuing best-effort; REFLEX_RT_STRICT=1 makes this fatal)")).c_str());
      ok = false;
    }
  } else {
    (void)rt::set_normal();
  }
  return ok;
}

// Touch what the calling thread's stack really has below the caller (at most `want` bytes), so a
// task on RTAI's 16 KiB rt_thread_create stack is pre-faulted instead of overrunning its guard.
void prefault_own_stack(std::size_t want) noexcept {
  pthread_attr_t a;
  if (pthread_getattr_np(pthread_self(), &a) != 0) return;
  void* lo = nullptr;
  std::size_t size = 0;
  const bool got = pthread_attr_getstack(&a, &lo, &size) == 0;
  pthread_attr_destroy(&a);
  if (!got || !lo) return;
  const char here = 0;
  const auto room = reinterpret_cast<std::uintptr_t>(&here) - reinterpret_cast<std::uintptr_t>(lo);
  constexpr std::size_t kMargin = 8 * 1024;  // prefault_stack's own frame and what the caller runs next
  if (room <= kMargin + 4096) return;
  rt::prefault_stack(room - kMargin < want ? room - kMargin : want);
}

// The task of a thread is deleted when the thread ends (as RTAI does when a Linux task exits).
struct ThreadExit {
  TaskSlot* t = nullptr;
  ~ThreadExit() {
    if (t && self() == t) rt_task_delete(reinterpret_cast<RT_TASK*>(t));
  }
};
thread_local ThreadExit t_exit;

void delete_self(Registry& r, TaskSlot& t) noexcept {
  if (t.hard) (void)rt::set_normal();
  forget_task(r, t);
  r.h->registry_lock.lock();
  t.state.store(0, std::memory_order_release);
  t.name = 0;
  r.h->registry_lock.unlock();
  t.life.unlock();
  set_self(nullptr);
  t_exit.t = nullptr;
  poll_notify(r);
}

RT_TASK* handle(TaskSlot* t) noexcept { return reinterpret_cast<RT_TASK*>(t); }

}  // namespace

TaskSlot* self_or_implicit() noexcept {
  if (TaskSlot* t = self()) return t;
  Registry* r = registry();
  if (!r) return nullptr;
  // An implicit task queues with the thread's Linux priority translated to RTAI's scale.
  // Ask the kernel (pthread_getschedparam may answer from glibc's cache).
  const int policy = ::sched_getscheduler(0);
  sched_param sp{};
  ::sched_getparam(0, &sp);
  const int prio = (policy == SCHED_FIFO || policy == SCHED_RR) ? 99 - sp.sched_priority : RT_SCHED_LINUX_PRIORITY;
  TaskSlot* t = nullptr;
  try {
    t = make_task(*r, 0, prio, policy, 0, true, 0);
  } catch (...) {
  }
  if (t) {
    set_self(t);
    t_exit.t = t;
  }
  return t;
}

}  // namespace reflex::rtai

using namespace reflex;
using namespace reflex::rtai;

extern "C" {

RT_TASK* rt_task_init_schmod(unsigned long name, int priority, int /*stack_size*/, int max_msg_size, int policy,
                             int cpus_allowed) {
  Registry* r = registry();
  if (!r) return nullptr;
  if (TaskSlot* old = self()) {
    if (!old->implicit) {  // RTAI: a thread that already is a task gets its task back (re-pinned)
      old->cpus = static_cast<std::uint32_t>(cpus_allowed);
      if (auto cpus = cpus_of_mask(old->cpus); !cpus.empty()) (void)rt::pin_to_cpus(cpus);
      return handle(old);
    }
    delete_self(*r, *old);  // an implicit task is replaced by the real one
  }
  if (priority < 0) priority = 0;
  if (priority > RT_SCHED_LOWEST_PRIORITY) priority = RT_SCHED_LOWEST_PRIORITY;
  if (policy != SCHED_FIFO && policy != SCHED_RR && policy != SCHED_OTHER) policy = SCHED_FIFO;
  TaskSlot* t = make_task(*r, name, priority, policy, static_cast<std::uint32_t>(cpus_allowed), false, max_msg_size);
  if (!t) return nullptr;
  set_self(t);
  t->cpu_at_periodic_ns = task_cpu_ns(*t);
  t_exit.t = t;
  const bool ok = apply_sched(*t, policy, true);
  // RTAI gives the task port I/O (iopl(3)) so that inb/outb work from user space.
  if (::iopl(3) != 0) {
    const std::string m = std::string("iopl(3): ") + std::strerror(errno) +
                          " (needs root or CAP_SYS_RAWIO and a kernel with CONFIG_X86_IOPL_IOPERM): port I/O "
                          "(inb/outb) from this task will fault";
    warn_once("iopl", m.c_str());
  }
  if (!ok && strict_mode()) {
    std::fprintf(stderr, "reflex-rtai: rt_task_init_schmod fails: REFLEX_RT_STRICT=1 and the RT set-up was refused\n");
    delete_self(*r, *t);
    return nullptr;
  }
  return handle(t);
}

RT_TASK* rt_task_init(unsigned long name, int priority, int stack_size, int max_msg_size) {
  return rt_task_init_schmod(name, priority, stack_size, max_msg_size, SCHED_FIFO, 0xFF);
}

RT_TASK* rt_thread_init(unsigned long name, int priority, int max_msg_size, int policy, int cpus_allowed) {
  return rt_task_init_schmod(name, priority, 0, max_msg_size, policy, cpus_allowed);
}

int rt_task_delete(RT_TASK* task) {
  Registry* r = registry_if_open();
  TaskSlot* t = task ? task_of(task) : self();
  if (!r || !t) return -EINVAL;
  if (t != self()) return -EPERM;  // RTAI LXRT: only the task's own thread deletes it
  delete_self(*r, *t);
  return 0;
}

int rt_thread_delete(RT_TASK* task) {
  rt_make_soft_real_time();
  return rt_task_delete(task);
}

long rt_thread_create(void* fun, void* args, int stack_size) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_t th{};
  long rc = 0;
  if (pthread_attr_setstacksize(&attr, static_cast<std::size_t>(stack_size > RT_THREAD_STACK_MIN ? stack_size
                                                                                                   : RT_THREAD_STACK_MIN)) == 0 &&
      pthread_create(&th, &attr, reinterpret_cast<void* (*)(void*)>(fun), args) == 0)
    rc = static_cast<long>(th);
  pthread_attr_destroy(&attr);
  return rc;
}

int rt_thread_join(long thread) { return pthread_join(static_cast<pthread_t>(thread), nullptr); }

RT_TASK* rt_whoami(void) { return handle(self()); }
RT_TASK* rt_agent(void) { return handle(self()); }
RT_TASK* rt_buddy(void) { return handle(self()); }
RT_TASK* rt_lxrt_whoami(void) { return handle(self()); }
int rt_gettid(void) { return static_cast<int>(::syscall(SYS_gettid)); }

pid_t rt_get_linux_tid(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  return t ? t->tid : -EINVAL;
}

int rt_get_prio(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  return t ? t->base_prio : -EINVAL;
}

int rt_get_inher_prio(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  return t ? t->prio : -EINVAL;
}

int rt_get_priorities(RT_TASK* task, int* priority, int* base_priority) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t || !priority || !base_priority) return -EINVAL;
  *priority = t->prio;
  *base_priority = t->base_prio;
  return 0;
}

int rt_task_get_info(RT_TASK* task, RT_TASK_INFO* info) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t || !info) return -EINVAL;
  info->period = t->period_counts;
  info->base_priority = t->base_prio;
  info->priority = t->prio;
  return 0;
}

int rt_change_prio(RT_TASK* task, int priority) {
  TaskSlot* t = task_of(task);
  if (!t || priority < 0) return -EINVAL;
  const int old = t->base_prio;
  const bool inherited = t->prio < t->base_prio;
  t->base_prio = priority;
  if (!inherited || priority < t->prio) t->prio = priority;
  if (t->policy != SCHED_OTHER || t->hard) {
    sched_param sp{};
    sp.sched_priority = linux_prio(t->prio);
    ::sched_setscheduler(t->tid, t->hard ? SCHED_FIFO : t->policy, &sp);  // tid works across processes
  }
  return old;
}

void rt_set_sched_policy(RT_TASK* task, int policy, int /*rr_quantum_ns*/) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t) return;
  t->policy = policy == RT_SCHED_RR ? SCHED_RR : SCHED_FIFO;
  sched_param sp{};
  sp.sched_priority = linux_prio(t->prio);
  ::sched_setscheduler(t->tid, t->policy, &sp);
}

void rt_set_runnable_on_cpus(RT_TASK* task, unsigned long cpu_mask) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t) return;
  t->cpus = static_cast<std::uint32_t>(cpu_mask);
  cpu_set_t set;
  CPU_ZERO(&set);
  const long n = ::sysconf(_SC_NPROCESSORS_ONLN);
  for (int c = 0; c < 32 && c < n; ++c)
    if (cpu_mask & (1ul << c)) CPU_SET(c, &set);
  if (CPU_COUNT(&set) > 0) ::sched_setaffinity(t->tid, sizeof set, &set);
}

void rt_set_runnable_on_cpuid(RT_TASK* task, unsigned int cpuid) {
  if (cpuid < 32) rt_set_runnable_on_cpus(task, 1ul << cpuid);
}

int rt_task_yield(void) {
  ::sched_yield();
  return 0;
}

int rt_task_yield_cpu(void) { return rt_task_yield(); }

void rt_make_hard_real_time(void) {
  TaskSlot* t = self();
  if (!t) {
    warn_once("hard-notask", "rt_make_hard_real_time: the calling thread is no task (call rt_task_init_schmod first)");
    return;
  }
  const bool ok = apply_sched(*t, SCHED_FIFO, true);
  prefault_own_stack(64 * 1024);  // also when refused: harmless, and the same stack use either way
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

// RTAI: the task of the Linux process/thread `pid` is made soft at once (returned; NULL if `pid`
// has no task). Here its thread is put back to its soft policy by tid, from this process.
RT_TASK* rt_force_task_soft(int pid) {
  Registry* r = registry();
  if (!r || pid <= 0) return nullptr;
  for (std::uint32_t i = 0; i < r->lim.tasks; ++i) {
    TaskSlot& t = r->tasks[i];
    if (t.state.load(std::memory_order_acquire) != 1 || t.tid != pid || task_dead(t)) continue;
    if (t.hard) {
      sched_param sp{};
      const bool rt_policy = t.policy == SCHED_FIFO || t.policy == SCHED_RR;
      sp.sched_priority = rt_policy ? linux_prio(t.prio) : 0;
      (void)::sched_setscheduler(t.tid, rt_policy ? t.policy : SCHED_OTHER, &sp);
      t.hard = 0;
    }
    return handle(&t);
  }
  return nullptr;
}

int rt_is_hard_real_time(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  return t && t->hard ? 1 : 0;
}

void rt_allow_nonroot_hrt(void) {}

// ---- suspension (RTAI api.c: a depth count; a resume before the suspend cancels it) ----

int rt_task_suspend_until(RT_TASK* task, RTIME time);

int rt_task_suspend(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t) return -EINVAL;
  t->self_lock.lock();
  if (t->suspdepth != 0) {
    const int d = ++t->suspdepth;
    t->self_lock.unlock();
    return d;
  }
  t->suspdepth = 1;
  if (t != self()) {  // another task stops at its next rt_task_wait_period / rt_sleep (see README)
    t->self_lock.unlock();
    return 1;
  }
  prepare_park(*t, WaitKind::suspend, t->index);
  const Wake w = park(t->self_lock, *t, std::nullopt, false);
  int rc = t->suspdepth;
  if (w != Wake::ok) {
    t->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
    rc = RTE_UNBLKD;
  }
  t->self_lock.unlock();
  return rc;
}

int rt_task_suspend_if(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t) return -EINVAL;
  t->self_lock.lock();
  if (t->suspdepth < 0) ++t->suspdepth;
  const int d = t->suspdepth;
  t->self_lock.unlock();
  return d;
}

int rt_task_suspend_until(RT_TASK* task, RTIME time) {
  TaskSlot* t = task ? task_of(task) : self();
  if (!t) return -EINVAL;
  const TimePoint deadline = deadline_at(time);
  t->self_lock.lock();
  if (t->suspdepth != 0) {
    const int d = ++t->suspdepth;
    t->self_lock.unlock();
    return d;
  }
  if (monotonic_now() >= deadline) {
    t->self_lock.unlock();
    return RTE_TMROVRN;
  }
  t->suspdepth = 1;
  if (t != self()) {
    t->self_lock.unlock();
    return 1;
  }
  prepare_park(*t, WaitKind::suspend, t->index);
  const Wake w = park(t->self_lock, *t, deadline, false);
  int rc = t->suspdepth;
  if (w != Wake::ok) {
    t->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
    t->suspdepth = 0;
    rc = w == Wake::timeout ? RTE_TIMOUT : RTE_UNBLKD;
  }
  t->self_lock.unlock();
  return rc;
}

int rt_task_suspend_timed(RT_TASK* task, RTIME delay) { return rt_task_suspend_until(task, now_counts() + delay); }

int rt_task_resume(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  if (!t) return -EINVAL;
  t->self_lock.lock();
  if (--t->suspdepth == 0 && t->parked.load(std::memory_order_acquire) &&
      t->wait_kind == static_cast<std::uint32_t>(WaitKind::suspend))
    grant(*t, Wake::ok);
  t->self_lock.unlock();
  return 0;
}

int rt_task_masked_unblock(RT_TASK* task, unsigned long /*mask*/) {
  TaskSlot* t = task_of(task);
  if (!t) return -EINVAL;
  request_unblock(*t);
  return 0;
}

// ---- user-space flags (FORCE_SOFT: the task goes soft at its next wait) ----

unsigned long rt_get_usp_flags(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  return t ? t->usp_flags : 0;
}
unsigned long rt_get_usp_flags_mask(RT_TASK* task) {
  TaskSlot* t = task ? task_of(task) : self();
  return t ? t->usp_flags_mask : 0;
}
void rt_set_usp_flags(RT_TASK* task, unsigned long flags) {
  if (TaskSlot* t = task ? task_of(task) : self()) t->usp_flags = static_cast<std::uint32_t>(flags);
}
void rt_set_usp_flags_mask(unsigned long flags_mask) {
  if (TaskSlot* t = self()) t->usp_flags_mask = static_cast<std::uint32_t>(flags_mask);
}

int rt_task_use_fpu(RT_TASK* task, int /*use_fpu_flag*/) { return task_of(task) ? 0 : -EINVAL; }
int rt_buddy_task_use_fpu(RT_TASK* task, int use_fpu_flag) { return rt_task_use_fpu(task, use_fpu_flag); }
void rt_linux_use_fpu(int /*use_fpu_flag*/) {}

int reflex_rtai_iopl(void) { return ::iopl(3); }

void rt_grow_and_lock_stack(int incr) {
  if (incr > 0) reflex::rt::prefault_stack(static_cast<std::size_t>(incr));
  (void)reflex::rt::lock_memory();
}

}  // extern "C"

namespace reflex::rtai {

// [rt-safe] At a waiting point: honour a pending suspension by another task and FORCE_SOFT.
void honour_requests(TaskSlot& me) noexcept {
  if ((me.usp_flags & me.usp_flags_mask & FORCE_SOFT) != 0) {
    me.usp_flags &= ~static_cast<std::uint32_t>(FORCE_SOFT);
    rt_make_soft_real_time();
  }
  me.self_lock.lock();
  if (me.suspdepth > 0) {
    prepare_park(me, WaitKind::suspend, me.index);
    if (park(me.self_lock, me, std::nullopt, false) != Wake::ok) me.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  }
  me.self_lock.unlock();
}

}  // namespace reflex::rtai
