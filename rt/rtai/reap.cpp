// Reclaiming what dead tasks and dead processes leave behind (see core.hpp): a task whose thread or
// process died (its life mutex is OWNER_DIED) leaves its queue place, releases the mailbox turns
// and resource semaphores it held and fails its message partners; objects whose creating process is
// gone are deleted (their waiters return RTE_OBJREM), as RTAI does when a process terminates.
#include <cerrno>

#include "rt/rtai/core.hpp"
#include "shared/shm_region.hpp"

namespace reflex::rtai {

namespace {

// Leave the queue `t` is parked in (t is dead or is the caller; no object lock held).
void leave_wait(Registry& r, TaskSlot& t) noexcept {
  const auto kind = static_cast<WaitKind>(t.wait_kind);
  if (kind == WaitKind::sem || kind == WaitKind::cond || kind == WaitKind::bits) {
    if (SemObj* s = r.sem_by_ref(t.wait_obj)) {
      s->lock.lock();
      sem_unqueue(r, *s, t);
      s->lock.unlock();
    }
  } else if ((kind == WaitKind::mbx_data || kind == WaitKind::mbx_space) && t.wait_obj < r.lim.mbx) {
    MbxObj& m = r.mbx[t.wait_obj];
    m.lock.lock();
    if (m.data_waiter == t.index) m.data_waiter = kNone;
    if (m.space_waiter == t.index) m.space_waiter = kNone;
    m.lock.unlock();
  }
  t.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
}

// Whether `task` owns `s` (its owner is written under its lock, so it is read under it too).
bool owned_by(SemObj& s, std::uint32_t task) noexcept {
  s.lock.lock();
  const bool mine = s.owner == task;
  s.lock.unlock();
  return mine;
}

// Give up the turns and resource semaphores `t` owns (their next waiters get them).
void release_owned(Registry& r, TaskSlot& t) noexcept {
  for (std::uint32_t i = 0; i < r.lim.sems; ++i) {
    SemObj& s = r.sems[i];
    if (s.state.load(std::memory_order_acquire) == 1 && owned_by(s, t.index)) sem_release_for(r, s, t.index);
  }
  for (std::uint32_t i = 0; i < r.lim.mbx; ++i) {
    MbxObj& m = r.mbx[i];
    if (m.state.load(std::memory_order_acquire) != 1) continue;
    for (SemObj* s : {&m.sndsem, &m.rcvsem})
      if (owned_by(*s, t.index)) sem_release_for(r, *s, t.index);
  }
}

// A small cache of process liveness for one reap pass (reading /proc once per process).
struct AliveCache {
  struct Entry {
    std::int32_t pid;
    std::uint64_t starttime;
    bool gone;
  } e[32];
  int n = 0;
  bool gone(const Creator& c) noexcept {
    if (c.pid == 0) return false;
    for (int i = 0; i < n; ++i)
      if (e[i].pid == c.pid && e[i].starttime == c.starttime) return e[i].gone;
    const bool g = creator_gone(c);
    if (n < 32) e[n++] = Entry{c.pid, c.starttime, g};
    return g;
  }
};

// Kill every live object of `objs[0..n)` whose creator is gone (checked again under the lock).
template <class Obj, class Kill>
void reap_orphans(Registry& r, Obj* objs, std::uint32_t n, AliveCache& alive, Kill kill) noexcept {
  for (std::uint32_t i = 0; i < n; ++i) {
    Obj& o = objs[i];
    if (o.state.load(std::memory_order_acquire) != 1 || !alive.gone(o.creator)) continue;
    r.h->registry_lock.lock();
    if (o.state.load(std::memory_order_relaxed) == 1 && alive.gone(o.creator)) kill(r, o);
    r.h->registry_lock.unlock();
  }
}

void reap_objects(Registry& r) noexcept {
  AliveCache alive;
  reap_orphans(r, r.sems, r.lim.sems, alive, [](Registry& reg, SemObj& s) { sem_kill(reg, s); });
  reap_orphans(r, r.mbx, r.lim.mbx, alive, [](Registry& reg, MbxObj& m) { mbx_kill(reg, m); });
  for (std::uint32_t i = 0; i < r.lim.shm; ++i) {
    ShmRec& s = r.shm[i];
    if (s.state.load(std::memory_order_acquire) != 1) continue;
    r.h->registry_lock.lock();
    if (s.state.load(std::memory_order_relaxed) == 1) {
      bool any = false;
      for (auto& u : s.users) {
        if (u.proc.pid != 0 && alive.gone(u.proc)) u = ShmRec::User{};
        any = any || u.proc.pid != 0;
      }
      if (!any) shm_delete_record(r, s);
    }
    r.h->registry_lock.unlock();
  }
}

}  // namespace

void forget_task(Registry& r, TaskSlot& t) noexcept {
  leave_wait(r, t);
  msg_forget_task(r, t);
  release_owned(r, t);
}

void free_dead_holder(Registry& r, std::uint64_t name) noexcept {
  // A task's name is written under registry_lock (its owner may be deleting it right now): read
  // it there; reclaim (which takes the lock itself) after.
  std::uint32_t holders[8];
  std::uint32_t n = 0;
  r.h->registry_lock.lock();
  for (std::uint32_t i = 0; i < r.lim.tasks && n < 8; ++i)
    if (r.tasks[i].state.load(std::memory_order_acquire) == 1 && r.tasks[i].name == name) holders[n++] = i;
  r.h->registry_lock.unlock();
  for (std::uint32_t k = 0; k < n; ++k) {
    TaskSlot& t = r.tasks[holders[k]];
    if (t.state.load(std::memory_order_acquire) == 1 && task_dead(t)) reclaim_task(r, t);
  }
  AliveCache alive;
  r.h->registry_lock.lock();
  for (std::uint32_t i = 0; i < r.lim.sems; ++i) {
    SemObj& s = r.sems[i];
    if (s.state.load(std::memory_order_relaxed) == 1 && s.name == name && alive.gone(s.creator)) sem_kill(r, s);
  }
  for (std::uint32_t i = 0; i < r.lim.mbx; ++i) {
    MbxObj& m = r.mbx[i];
    if (m.state.load(std::memory_order_relaxed) == 1 && m.name == name && alive.gone(m.creator)) mbx_kill(r, m);
  }
  for (std::uint32_t i = 0; i < r.lim.shm; ++i) {
    ShmRec& s = r.shm[i];
    if (s.state.load(std::memory_order_relaxed) != 1 || s.name != name) continue;
    bool any = false;
    for (auto& u : s.users) {
      if (u.proc.pid != 0 && alive.gone(u.proc)) u = ShmRec::User{};
      any = any || u.proc.pid != 0;
    }
    if (!any) shm_delete_record(r, s);
  }
  r.h->registry_lock.unlock();
}

bool reclaim_task(Registry& r, TaskSlot& t) noexcept {
  if (t.state.load(std::memory_order_acquire) != 1 || !task_dead(t)) return false;
  const int rc = pthread_mutex_trylock(&t.life.m);
  if (rc == 0) t.life.unlock();  // its owner let go meanwhile: not ours to reclaim
  if (rc != EOWNERDEAD) return false;
  pthread_mutex_consistent(&t.life.m);  // we own the life mutex now: nobody else reclaims this slot
  forget_task(r, t);
  r.h->registry_lock.lock();
  t.state.store(0, std::memory_order_release);
  r.h->registry_lock.unlock();
  t.life.unlock();
  poll_notify(r);
  return true;
}

void reap(Registry& r) noexcept {
  for (std::uint32_t i = 0; i < r.lim.tasks; ++i) {
    TaskSlot& t = r.tasks[i];
    if (t.state.load(std::memory_order_acquire) == 1 && task_dead(t)) reclaim_task(r, t);
  }
  reap_objects(r);
}

}  // namespace reflex::rtai
