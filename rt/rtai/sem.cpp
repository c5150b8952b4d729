// RTAI semaphores (counting, binary, resource), barriers, condition variables and rt_poll over the
// shm registry (core.hpp: queue under the object's lock, park on the task's futex word, wake by
// grant). Return values follow RTAI's base/ipc/sem: counts on success, RTE_* codes otherwise.
#include <linux/futex.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <optional>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_mbx.h"
#include "rt/rtai/include/rtai_sem.h"

namespace reflex::rtai {

namespace {

// Priority inheritance for resource semaphores: the owner runs at least at the priority of its
// best waiter (RTAI's pass_prio). Works across processes via the owner's tid (needs privileges;
// without them the owner keeps its priority, which only delays, never breaks, correctness).
void inherit(TaskSlot& owner, int prio) noexcept {
  if (prio >= owner.prio) return;
  owner.prio = prio;
  if (owner.hard || owner.policy != SCHED_OTHER) {
    sched_param sp{};
    sp.sched_priority = linux_prio(prio);
    ::sched_setscheduler(owner.tid, SCHED_FIFO, &sp);
  }
}

void restore_prio(TaskSlot& t) noexcept {
  if (t.prio == t.base_prio) return;
  t.prio = t.base_prio;
  if (t.hard || t.policy != SCHED_OTHER) {
    sched_param sp{};
    sp.sched_priority = linux_prio(t.prio);
    ::sched_setscheduler(t.tid, t.hard ? SCHED_FIFO : t.policy, &sp);
  }
}

// The owner's priority after a waiter left: its base, or the best remaining waiter's.
void reprio(Registry& r, TaskSlot& owner, std::uint32_t head) noexcept {
  int best = owner.base_prio;
  for (std::uint32_t i = head; i != kNone; i = r.tasks[i].next) best = r.tasks[i].prio < best ? r.tasks[i].prio : best;
  if (best == owner.prio) return;
  restore_prio(owner);
  inherit(owner, best);
}

bool owned(const SemObj& s) noexcept { return s.kind > 0 || s.turn; }

// One event to `s` (lock held; ownership already checked): the count goes up and the first live
// waiter is released (a resource or turn passes straight to it). Dead waiters are dropped.
void signal_locked(Registry& r, SemObj& s) noexcept {
  if (s.kind != 0) {
    if (++s.count > 1) s.count = 1;
  } else {
    ++s.count;
  }
  while (TaskSlot* t = pop(r, s.head)) {
    if (t->state.load(std::memory_order_acquire) != 1 || task_dead(*t)) {
      if (t->wait_kind == static_cast<std::uint32_t>(WaitKind::sem) && ++s.count > 1 && s.kind != 0) s.count = 1;
      t->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
      continue;
    }
    if (owned(s)) {
      s.owner = t->index;
      s.depth = 1;
      if (s.kind > 0)
        for (std::uint32_t i = s.head; i != kNone; i = r.tasks[i].next) inherit(*t, r.tasks[i].prio);
    }
    grant(*t, Wake::ok);
    return;
  }
  if (owned(s)) {
    s.owner = kNone;
    s.depth = 0;
  }
}

void broadcast_locked(Registry& r, SemObj& s) noexcept {
  while (TaskSlot* t = pop(r, s.head)) {
    if (t->state.load(std::memory_order_acquire) == 1 && !task_dead(*t)) grant(*t, Wake::ok);
    else t->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  }
  s.count = 0;
}

int wake_code(Wake w) noexcept {
  switch (w) {
    case Wake::ok: return 0;
    case Wake::timeout: return RTE_TIMOUT;
    case Wake::removed: return RTE_OBJREM;
    case Wake::unblocked: return RTE_UNBLKD;
  }
  return RTE_OBJINV;
}

bool passed(std::optional<TimePoint> d) noexcept { return d && monotonic_now() >= *d; }

// Take the object's lock if it is alive (initialised, not deleted); false, unlocked, if not.
bool lock_live(SemObj& s) noexcept {
  s.lock.lock();
  if (s.state.load(std::memory_order_relaxed) == 1) return true;
  s.lock.unlock();
  return false;
}

}  // namespace

void sem_reset(SemObj& s, int value, int type) noexcept {
  int kind = (type & 3) - 2;  // RTAI: CNT_SEM 0, BIN_SEM -1, RES_SEM 1 (type bits 0 behave binary)
  if (kind < -1) kind = -1;
  s.kind = kind;
  s.fifo = (kind != 1 && (type & FIFO_Q)) ? 1u : 0u;
  s.restype = 0;
  s.depth = 0;
  s.owner = kNone;
  s.head = kNone;
  s.barrier = 0;
  if (kind < 0) {
    s.count = value > 1 ? 1 : value;
  } else if (kind > 0) {
    s.count = 1;
    s.restype = value;  // RESEM_RECURS (1) nests, RESEM_BINSEM (0) blocks, RESEM_CHEKWT (-1) refuses
  } else {
    s.count = value;
  }
}

bool sem_unqueue(Registry& r, SemObj& s, TaskSlot& t) noexcept {
  if (!dequeue(r, s.head, t)) return false;
  if (t.wait_kind == static_cast<std::uint32_t>(WaitKind::sem) && ++s.count > 1 && s.kind != 0) s.count = 1;
  t.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  if (s.kind > 0 && s.owner != kNone) reprio(r, r.tasks[s.owner], s.head);  // give back what t lent
  return true;
}

int sem_wait(SemObj& s, std::optional<TimePoint> deadline, bool only_if) noexcept {
  TaskSlot* me = self_or_implicit();
  Registry* rp = registry_if_open();
  if (!me || !rp) return RTE_OBJINV;
  Registry& r = *rp;
  if (!lock_live(s)) return RTE_OBJINV;
  const int count = s.count;
  if (count > 0) {
    --s.count;
    if (owned(s)) {
      s.owner = me->index;
      s.depth = 1;
    }
    s.lock.unlock();
    return count;
  }
  if (s.kind > 0 && s.owner == me->index && s.restype != 0) {
    const int rc = s.restype > 0 ? ++s.depth : RTE_DEADLOK;
    s.lock.unlock();
    return rc;
  }
  if (only_if || passed(deadline)) {
    s.lock.unlock();
    return only_if ? count : RTE_TIMOUT;
  }
  --s.count;
  prepare_park(*me, WaitKind::sem, s.ref);
  enqueue(r, s.head, *me, s.fifo != 0);
  if (s.kind > 0 && s.owner != kNone) inherit(r.tasks[s.owner], me->prio);
  const Wake w = park(s.lock, *me, deadline, true);
  int rc;
  if (w == Wake::ok) {
    rc = s.count;  // RTAI returns the count left when the waiter was released
  } else if (w == Wake::removed) {
    rc = RTE_OBJREM;
  } else {
    sem_unqueue(r, s, *me);
    rc = wake_code(w);
  }
  s.lock.unlock();
  return rc;
}

int sem_signal(SemObj& s) noexcept {
  Registry* rp = registry_if_open();
  if (!rp) return RTE_OBJINV;
  if (!lock_live(s)) return RTE_OBJINV;
  if (s.kind > 0) {
    TaskSlot* me = self();
    const bool mine = me && s.owner == me->index;
    if (s.restype != 0 && !mine) {
      s.lock.unlock();
      return RTE_PERM;
    }
    if (mine && s.depth > 1) {
      --s.depth;
      s.lock.unlock();
      return 0;
    }
    if (s.owner != kNone) restore_prio(rp->tasks[s.owner]);
  }
  signal_locked(*rp, s);
  s.lock.unlock();
  poll_notify(*rp);
  return 0;
}

void sem_release_for(Registry& r, SemObj& s, std::uint32_t owner) noexcept {
  s.lock.lock();
  if (s.state.load(std::memory_order_relaxed) == 1 && s.owner == owner) {
    s.depth = 1;
    signal_locked(r, s);
  }
  s.lock.unlock();
  poll_notify(r);
}

void sem_kill(Registry& r, SemObj& s) noexcept {
  s.lock.lock();
  s.state.store(0, std::memory_order_release);
  while (TaskSlot* t = pop(r, s.head)) grant(*t, Wake::removed);
  if (s.kind > 0 && s.owner != kNone && s.owner < r.lim.tasks) restore_prio(r.tasks[s.owner]);
  s.owner = kNone;
  s.name = 0;
  s.lock.unlock();
  poll_notify(r);
}

namespace {

int sem_broadcast(SemObj& s) noexcept {
  Registry& r = *registry_if_open();
  if (!lock_live(s)) return RTE_OBJINV;
  broadcast_locked(r, s);
  s.lock.unlock();
  poll_notify(r);
  return 0;
}

int sem_barrier(SemObj& s) noexcept {
  TaskSlot* me = self_or_implicit();
  Registry* rp = registry_if_open();
  if (!me || !rp) return RTE_OBJINV;
  Registry& r = *rp;
  if (!lock_live(s)) return RTE_OBJINV;
  if (s.barrier == 0) {  // first use: the count given at init is the number of tasks to gather
    s.barrier = s.count < 1 ? 1 : s.count;
    s.count = 0;
    s.kind = static_cast<std::int32_t>(SemKind::counting);
  }
  if (1 - s.count >= s.barrier) {  // the last one to arrive releases all
    broadcast_locked(r, s);
    s.lock.unlock();
    return 0;
  }
  --s.count;
  prepare_park(*me, WaitKind::sem, s.ref);
  enqueue(r, s.head, *me, s.fifo != 0);
  const Wake w = park(s.lock, *me, std::nullopt, true);
  int rc = -1;  // RTAI: -1 for the tasks that waited
  if (w == Wake::removed) {
    rc = RTE_OBJREM;
  } else if (w != Wake::ok) {
    sem_unqueue(r, s, *me);
    rc = wake_code(w);
  }
  s.lock.unlock();
  return rc;
}

int cond_signal(SemObj& c) noexcept {
  Registry& r = *registry_if_open();
  if (!lock_live(c)) return RTE_OBJINV;
  while (TaskSlot* t = pop(r, c.head)) {
    if (t->state.load(std::memory_order_acquire) == 1 && !task_dead(*t)) {
      grant(*t, Wake::ok);
      break;
    }
    t->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  }
  c.lock.unlock();
  return 0;
}

// RTAI's rt_cond_wait*: the caller must own `mtx` (a resource semaphore it holds); it is released
// completely while waiting and taken back (at its recursion depth) before returning.
int cond_wait(SemObj& c, SemObj& mtx, std::optional<TimePoint> deadline) noexcept {
  TaskSlot* me = self_or_implicit();
  Registry* rp = registry_if_open();
  if (!me || !rp) return RTE_OBJINV;
  Registry& r = *rp;
  c.lock.lock();  // lock order: condition, then mutex
  mtx.lock.lock();
  int rc = 0;
  if (c.state.load(std::memory_order_relaxed) != 1 || mtx.state.load(std::memory_order_relaxed) != 1) rc = RTE_OBJINV;
  else if (mtx.owner != me->index) rc = RTE_PERM;
  else if (passed(deadline)) rc = RTE_TIMOUT;
  if (rc != 0) {
    mtx.lock.unlock();
    c.lock.unlock();
    return rc;
  }
  prepare_park(*me, WaitKind::cond, c.ref);
  enqueue(r, c.head, *me, c.fifo != 0);
  const int depth = mtx.depth;
  if (mtx.kind > 0) restore_prio(*me);
  signal_locked(r, mtx);
  mtx.lock.unlock();
  poll_notify(r);
  const Wake w = park(c.lock, *me, deadline, true);
  if (w != Wake::ok && w != Wake::removed) sem_unqueue(r, c, *me);
  rc = wake_code(w);
  c.lock.unlock();
  if (sem_wait(mtx, std::nullopt, false) < RTE_LOWERR) {
    mtx.lock.lock();
    if (mtx.owner == me->index) mtx.depth = depth;
    mtx.lock.unlock();
  }
  return rc;
}

std::optional<TimePoint> until(RTIME time) noexcept { return deadline_at(time); }
std::optional<TimePoint> after(RTIME delay) noexcept { return deadline_after(delay); }

// Create (or, `named`, share) a semaphore called `name`.
SEM* sem_create(unsigned long name, int value, int type, bool named) noexcept {
  Registry* r = registry();
  if (!r) return nullptr;
  if (name != 0) free_dead_holder(*r, name);
  SemObj* found = nullptr;
  r->h->registry_lock.lock();
  if (name == 0) name = MAX_NAM2NUM + r->h->anon_names.fetch_add(1);
  if (named) {
    for (std::uint32_t i = 0; i < r->lim.sems && !found; ++i) {
      SemObj& s = r->sems[i];
      if (s.state.load(std::memory_order_relaxed) == 1 && s.name == name && s.named_refs > 0) {
        ++s.named_refs;
        found = &s;
      }
    }
  }
  if (!found && !name_in_use(*r, name)) {
    const Creator me = this_creator();
    for (std::uint32_t i = 0; i < r->lim.sems; ++i) {
      SemObj& s = r->sems[i];
      if (s.state.load(std::memory_order_relaxed) != 0) continue;
      s.lock.lock();
      s.name = name;
      s.creator = me;
      s.turn = 0;
      s.is_bits = 0;
      s.named_refs = named ? 1 : 0;
      sem_reset(s, value, type);
      s.state.store(1, std::memory_order_release);
      s.lock.unlock();
      found = &s;
      break;
    }
    if (!found) warn_once("sems-full", "rt_*sem_init: every semaphore slot is in use (REFLEX_RTAI_MAX_SEMS raises the limit)");
  }
  r->h->registry_lock.unlock();
  return reinterpret_cast<SEM*>(found);
}

// ---- rt_poll ----

bool poll_ready(struct rt_poll_s& p, int& polled) noexcept {
  void* what = p.what;
  if (!what) return false;  // already reported
  bool ready = false, gone = false;
  if (p.forwhat == RT_POLL_MBX_RECV || p.forwhat == RT_POLL_MBX_SEND) {
    MbxObj* m = mbx_of(what);
    if (!m) {
      gone = true;
    } else {
      m->lock.lock();
      ready = p.forwhat == RT_POLL_MBX_RECV ? m->avail > 0 : m->avail < m->size;
      m->lock.unlock();
    }
  } else if (p.forwhat == RT_POLL_SEM_WAIT_ALL || p.forwhat == RT_POLL_SEM_WAIT_ONE) {
    SemObj* s = sem_of(what);
    if (!s) {
      gone = true;
    } else {
      s->lock.lock();
      ready = s->count > 0;
      s->lock.unlock();
    }
  } else {
    gone = true;
  }
  if (gone) p.what = reinterpret_cast<void*>(static_cast<long>(RTE_OBJREM));
  else if (ready) p.what = nullptr;
  if (gone || ready) ++polled;
  return gone || ready;
}

int poll_once(struct rt_poll_s* pdsa, unsigned long nr) noexcept {
  int polled = 0;
  for (unsigned long i = 0; i < nr; ++i)
    if (pdsa[i].what != nullptr && reinterpret_cast<long>(pdsa[i].what) != RTE_OBJREM) poll_ready(pdsa[i], polled);
  return polled;
}

}  // namespace
}  // namespace reflex::rtai

using namespace reflex;
using namespace reflex::rtai;

extern "C" {

SEM* rt_typed_sem_init(unsigned long name, int value, int type) { return sem_create(name, value, type, false); }
SEM* rt_sem_init(unsigned long name, int value) { return rt_typed_sem_init(name, value, CNT_SEM); }
SEM* rt_typed_named_sem_init(const char* name, int value, int type) {
  return name ? sem_create(nam2num(name), value, type, true) : nullptr;
}
SEM* rt_named_sem_init(const char* name, int value) { return rt_typed_named_sem_init(name, value, CNT_SEM); }

int rt_sem_delete(SEM* sem) {
  SemObj* s = sem_of(sem);
  Registry* r = registry_if_open();
  if (!s || !r) return -EFAULT;  // RTAI LXRT: -EFAULT for what is no semaphore
  r->h->registry_lock.lock();
  if (s->state.load(std::memory_order_relaxed) == 1) sem_kill(*r, *s);
  r->h->registry_lock.unlock();
  return 0;
}

int rt_named_sem_delete(SEM* sem) {
  SemObj* s = sem_of(sem);
  Registry* r = registry_if_open();
  if (!s || !r) return RTE_OBJINV;
  r->h->registry_lock.lock();
  int left = 0;
  if (s->state.load(std::memory_order_relaxed) == 1) {
    if (s->named_refs > 1) left = --s->named_refs;
    else sem_kill(*r, *s);
  }
  r->h->registry_lock.unlock();
  return left;
}

int rt_sem_signal(SEM* sem) {
  SemObj* s = sem_of(sem);
  return s ? sem_signal(*s) : RTE_OBJINV;
}

int rt_sem_broadcast(SEM* sem) {
  SemObj* s = sem_of(sem);
  return s ? sem_broadcast(*s) : RTE_OBJINV;
}

int rt_sem_count(SEM* sem) {
  SemObj* s = sem_of(sem);
  if (!s) return RTE_OBJINV;
  s->lock.lock();
  const int c = s->count;
  s->lock.unlock();
  return c;
}

int rt_sem_wait(SEM* sem) {
  SemObj* s = sem_of(sem);
  return s ? sem_wait(*s, std::nullopt, false) : RTE_OBJINV;
}

int rt_sem_wait_if(SEM* sem) {
  SemObj* s = sem_of(sem);
  return s ? sem_wait(*s, std::nullopt, true) : RTE_OBJINV;
}

int rt_sem_wait_until(SEM* sem, RTIME time) {
  SemObj* s = sem_of(sem);
  return s ? sem_wait(*s, until(time), false) : RTE_OBJINV;
}

int rt_sem_wait_timed(SEM* sem, RTIME delay) {
  SemObj* s = sem_of(sem);
  return s ? sem_wait(*s, after(delay), false) : RTE_OBJINV;
}

int rt_sem_wait_barrier(SEM* sem) {
  SemObj* s = sem_of(sem);
  return s ? sem_barrier(*s) : RTE_OBJINV;
}

int rt_cond_signal(CND* cnd) {
  SemObj* c = sem_of(cnd);
  return c ? cond_signal(*c) : RTE_OBJINV;
}

int rt_cond_wait(CND* cnd, SEM* mutex) {
  SemObj* c = sem_of(cnd);
  SemObj* m = sem_of(mutex);
  return c && m ? cond_wait(*c, *m, std::nullopt) : RTE_OBJINV;
}

int rt_cond_wait_until(CND* cnd, SEM* mutex, RTIME time) {
  SemObj* c = sem_of(cnd);
  SemObj* m = sem_of(mutex);
  return c && m ? cond_wait(*c, *m, until(time)) : RTE_OBJINV;
}

int rt_cond_wait_timed(CND* cnd, SEM* mutex, RTIME delay) {
  SemObj* c = sem_of(cnd);
  SemObj* m = sem_of(mutex);
  return c && m ? cond_wait(*c, *m, after(delay)) : RTE_OBJINV;
}

int rt_poll(struct rt_poll_s* pdsa, unsigned long nr, RTIME timeout) {
  Registry* r = registry();
  TaskSlot* me = self_or_implicit();
  if (!r || !me || (!pdsa && nr > 0)) return RTE_OBJINV;
  // RTAI: 0 waits for ever, 1 only polls, < 0 is a relative and > 1 an absolute timeout (counts).
  std::optional<TimePoint> deadline;
  if (timeout < 0) deadline = deadline_after(-timeout);
  else if (timeout > 1) deadline = deadline_at(timeout);
  if (nr == 0 && timeout == 0) return 0;
  Header& h = *r->h;
  h.pollers.fetch_add(1, std::memory_order_seq_cst);
  int rc = 0;
  for (;;) {
    const std::uint32_t seq = h.poll_seq.load(std::memory_order_seq_cst);
    const int polled = poll_once(pdsa, nr);
    if (polled > 0) {
      rc = polled;
      break;
    }
    if (timeout == 1) break;
    const TimePoint now = monotonic_now();
    if (deadline && now >= *deadline) {
      rc = RTE_TIMOUT;
      break;
    }
    // A bounded wait: the poll word is shared by every poller of the namespace.
    TimePoint until = deadline && *deadline - now < std::chrono::milliseconds(200) ? *deadline
                                                                                     : now + std::chrono::milliseconds(200);
    const auto ns = until.time_since_epoch().count();
    timespec ts{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
    const long w = ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&h.poll_seq), FUTEX_WAIT_BITSET, seq, &ts,
                             nullptr, FUTEX_BITSET_MATCH_ANY);
    if (w != 0 && errno == EINTR) {
      rc = RTE_UNBLKD;
      break;
    }
    if (me->unblock_req.exchange(0) != 0) {
      rc = RTE_UNBLKD;
      break;
    }
    if (w != 0 && errno == ETIMEDOUT) reap_if_due(*r);
  }
  h.pollers.fetch_sub(1, std::memory_order_relaxed);
  return rc;
}

}  // extern "C"
