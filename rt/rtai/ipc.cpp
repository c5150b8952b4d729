// RTAI semaphores, mailboxes and intertask messages over the shm registry (see core.hpp for the
// parking protocol: queue under the object's lock, park on the task's futex word, wake by grant).
#include <cstring>
#include <optional>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_mbx.h"
#include "rt/rtai/include/rtai_msg.h"
#include "rt/rtai/include/rtai_sem.h"

namespace reflex::rtai {

namespace {

bool passed(std::optional<TimePoint> deadline) noexcept { return deadline && Clock::now() >= *deadline; }

Layout& L() noexcept { return *layout(); }

// Priority inheritance for resource semaphores: the owner runs at least at the priority of its
// best waiter (RTAI's pass_prio). Works across processes via the owner's tid (needs privileges;
// without them the owner keeps its priority, which only delays, never breaks, correctness).
void inherit(TaskSlot& owner, int prio) noexcept {
  if (prio >= owner.prio) return;
  owner.prio = prio;
  if (owner.hard || owner.policy != SCHED_OTHER) {
    sched_param sp{};
    sp.sched_priority = 99 - prio < 1 ? 1 : (99 - prio > 99 ? 99 : 99 - prio);
    ::sched_setscheduler(owner.tid, SCHED_FIFO, &sp);
  }
}

void restore_prio(TaskSlot& t) noexcept {
  if (t.prio == t.base_prio) return;
  t.prio = t.base_prio;
  if (t.hard || t.policy != SCHED_OTHER) {
    sched_param sp{};
    sp.sched_priority = 99 - t.prio < 1 ? 1 : (99 - t.prio > 99 ? 99 : 99 - t.prio);
    ::sched_setscheduler(t.tid, t.hard ? SCHED_FIFO : t.policy, &sp);
  }
}

// The owner's priority after a waiter left: its base, or the best remaining waiter's.
void reprio(Layout& l, TaskSlot& owner, std::uint32_t head) noexcept {
  int best = owner.base_prio;
  for (std::uint32_t i = head; i != kNone; i = l.tasks[i].next) best = l.tasks[i].prio < best ? l.tasks[i].prio : best;
  if (best == owner.prio) return;
  restore_prio(owner);
  inherit(owner, best);
}

}  // namespace

void sem_reset(SemObj& s, int value, int type) noexcept {
  const int kind = (type & 3) - 2;  // RTAI: CNT_SEM 0, BIN_SEM -1, RES_SEM 1
  s.kind = kind;
  s.fifo = (kind != 1 && (type & FIFO_Q)) ? 1u : 0u;
  s.restype = 0;
  s.depth = 0;
  s.owner = kNone;
  s.head = kNone;
  if (kind < 0) {
    s.count = value > 1 ? 1 : value;
  } else if (kind > 0) {
    s.count = 1;
    s.restype = value > 0 ? value : 0;  // RTAI: value > 0 allows recursive waits by the owner
    if (s.restype == 0) s.restype = -1;  // not recursive: a nested wait is RTE_DEADLOK
  } else {
    s.count = value;
  }
}

int sem_wait(SemObj& s, std::optional<TimePoint> deadline, bool only_if) noexcept {
  TaskSlot* me = self_or_implicit();
  if (!me) return RTE_OBJINV;
  Layout& l = L();
  s.lock.lock();
  if (s.state.load(std::memory_order_relaxed) != 1) {
    s.lock.unlock();
    return RTE_OBJINV;
  }
  const int count = s.count;
  if (count > 0) {
    --s.count;
    if (s.kind > 0) {
      s.owner = me->index;
      s.depth = 1;
    }
    s.lock.unlock();
    return count;
  }
  if (s.kind > 0 && s.owner == me->index) {
    const int r = s.restype > 0 ? ++s.depth : RTE_DEADLOK;
    s.lock.unlock();
    return r;
  }
  if (only_if) {
    s.lock.unlock();
    return count;  // <= 0: not taken, count unchanged
  }
  if (passed(deadline)) {
    s.lock.unlock();
    return RTE_TIMOUT;
  }
  --s.count;
  prepare_park(*me);
  enqueue(l, s.head, *me, s.fifo != 0);
  if (s.kind > 0 && s.owner != kNone) inherit(l.tasks[s.owner], me->prio);
  const Wake w = park(s.lock, *me, deadline);
  int r;
  if (w == Wake::timeout) {
    dequeue(l, s.head, *me);
    if (++s.count > 1 && s.kind != 0) s.count = 1;
    if (s.kind > 0 && s.owner != kNone) reprio(l, l.tasks[s.owner], s.head);  // give back what we lent
    r = RTE_TIMOUT;
  } else if (w == Wake::removed) {
    r = RTE_OBJREM;
  } else {
    r = s.count > 0 ? s.count : 0;
  }
  s.lock.unlock();
  return r;
}

int sem_signal(SemObj& s) noexcept {
  Layout& l = L();
  s.lock.lock();
  if (s.state.load(std::memory_order_relaxed) != 1) {
    s.lock.unlock();
    return RTE_OBJINV;
  }
  if (s.kind > 0) {
    TaskSlot* me = self();
    if (!me || s.owner != me->index) {
      s.lock.unlock();
      return RTE_PERM;
    }
    if (s.depth > 1) {
      --s.depth;
      s.lock.unlock();
      return 0;
    }
    restore_prio(*me);
  }
  if (s.kind != 0) {
    if (++s.count > 1) s.count = 1;
  } else {
    ++s.count;
  }
  if (TaskSlot* t = pop(l, s.head)) {
    if (s.kind > 0) {
      s.owner = t->index;  // ownership passes straight to the woken waiter
      s.depth = 1;
      for (std::uint32_t i = s.head; i != kNone; i = l.tasks[i].next) inherit(*t, l.tasks[i].prio);
    }
    grant(*t, Wake::ok);
  } else if (s.kind > 0) {
    s.owner = kNone;
    s.depth = 0;
  }
  s.lock.unlock();
  return 0;
}

namespace {

int sem_broadcast(SemObj& s) noexcept {
  Layout& l = L();
  s.lock.lock();
  if (s.state.load(std::memory_order_relaxed) != 1) {
    s.lock.unlock();
    return RTE_OBJINV;
  }
  while (TaskSlot* t = pop(l, s.head)) grant(*t, Wake::ok);
  s.count = 0;
  s.lock.unlock();
  return 0;
}

void sem_kill(SemObj& s) noexcept {
  Layout& l = L();
  s.lock.lock();
  s.state.store(0, std::memory_order_release);
  while (TaskSlot* t = pop(l, s.head)) grant(*t, Wake::removed);
  s.lock.unlock();
}

bool name_in_use(Layout& l, std::uint64_t name) noexcept {
  if (name == 0) return false;  // anonymous objects never clash
  return name_of_task_sem_or_mbx(l, name) || has_live_name(l.shm, name);
}

std::optional<TimePoint> until(RTIME time) noexcept { return counts_to_time(time); }
std::optional<TimePoint> after(RTIME delay) noexcept { return Clock::now() + counts_to_duration(delay); }

// ---- mailboxes ----

enum class Mode { block, wp, only_if };

std::uint32_t put(Layout& l, MbxObj& m, const char* src, std::uint32_t n) noexcept {
  const std::uint32_t room = m.size - m.avail;
  const std::uint32_t k = n < room ? n : room;
  std::byte* buf = l.arena + m.offset;
  std::uint32_t wr = (m.rd + m.avail) % m.size;
  for (std::uint32_t done = 0; done < k;) {
    const std::uint32_t chunk = (k - done) < (m.size - wr) ? (k - done) : (m.size - wr);
    std::memcpy(buf + wr, src + done, chunk);
    done += chunk;
    wr = (wr + chunk) % m.size;
  }
  m.avail += k;
  return k;
}

std::uint32_t get(Layout& l, MbxObj& m, char* dst, std::uint32_t n) noexcept {
  const std::uint32_t k = n < m.avail ? n : m.avail;
  const std::byte* buf = l.arena + m.offset;
  for (std::uint32_t done = 0; done < k;) {
    const std::uint32_t chunk = (k - done) < (m.size - m.rd) ? (k - done) : (m.size - m.rd);
    std::memcpy(dst + done, buf + m.rd, chunk);
    done += chunk;
    m.rd = (m.rd + chunk) % m.size;
  }
  m.avail -= k;
  return k;
}

void wake_one(Layout& l, std::uint32_t& waiter) noexcept {
  if (waiter != kNone) {
    grant(l.tasks[waiter], Wake::ok);
    waiter = kNone;
  }
}

int mbx_xfer(MBX* h, void* msg, int msg_size, std::optional<TimePoint> deadline, Mode mode, bool sending) noexcept {
  MbxObj* mp = mbx_of(h);
  if (!mp || mp->state.load() != 1 || msg_size < 0 || (!msg && msg_size > 0)) return RTE_OBJINV;
  MbxObj& m = *mp;
  Layout& l = L();
  SemObj& turn = sending ? m.sndsem : m.rcvsem;
  const int tr = sem_wait(turn, mode == Mode::block ? deadline : std::nullopt, mode != Mode::block);
  // Blocking: any value below RTE_LOWERR is success; non-blocking: the count taken (> 0).
  if (tr >= RTE_LOWERR || (mode != Mode::block && tr <= 0)) return msg_size;
  auto* p = static_cast<char*>(msg);
  auto rem = static_cast<std::uint32_t>(msg_size);
  TaskSlot* me = self();
  m.lock.lock();
  for (;;) {
    if (m.state.load() != 1) break;
    if (mode == Mode::only_if && (sending ? m.size - m.avail : m.avail) < rem) break;
    const std::uint32_t k = sending ? put(l, m, p, rem) : get(l, m, p, rem);
    p += k;
    rem -= k;
    if (k) wake_one(l, sending ? m.data_waiter : m.space_waiter);
    if (rem == 0 || mode != Mode::block || passed(deadline) || !me) break;
    prepare_park(*me);
    (sending ? m.space_waiter : m.data_waiter) = me->index;
    const Wake w = park(m.lock, *me, deadline);
    if (w != Wake::ok) {
      if ((sending ? m.space_waiter : m.data_waiter) == me->index) (sending ? m.space_waiter : m.data_waiter) = kNone;
      if (w == Wake::removed) break;
    }
  }
  m.lock.unlock();
  sem_signal(turn);
  return static_cast<int>(rem);
}

// ---- intertask messages ----

TaskSlot* msg_send(RT_TASK* to, unsigned long msg, std::optional<TimePoint> deadline, bool only_if, bool rpc,
                   unsigned long* reply) noexcept {
  TaskSlot* dst = task_of(to);
  TaskSlot* me = self_or_implicit();
  if (!dst || !me || dst == me) return nullptr;
  Layout& l = L();
  ShmMutex& lock = l.header.msg_lock;
  lock.lock();
  prepare_park(*me);
  me->send_to = dst->index;
  if (dst->recv_waiting && (dst->recv_filter == kNone || dst->recv_filter == me->index)) {
    dst->recv_waiting = 0;
    dst->recv_msg = msg;
    dst->recv_from = me->index;
    grant(*dst, Wake::ok);
    if (!rpc) {
      lock.unlock();
      return dst;
    }
    me->msg_state = 2;
  } else if (only_if || passed(deadline)) {
    lock.unlock();
    return nullptr;
  } else {
    me->send_msg = msg;
    me->send_rpc = rpc ? 1 : 0;
    me->msg_state = 1;
    enqueue(l, dst->senders_head, *me, false);
  }
  const Wake w = park(lock, *me, deadline);
  TaskSlot* r = dst;
  if (w == Wake::timeout) {
    if (me->msg_state == 1) dequeue(l, dst->senders_head, *me);
    r = nullptr;
  } else if (w == Wake::removed) {
    r = nullptr;
  } else if (rpc && reply) {
    *reply = me->reply;
  }
  me->msg_state = 0;
  lock.unlock();
  return r;
}

TaskSlot* msg_receive(RT_TASK* from, unsigned long* msg, std::optional<TimePoint> deadline, bool only_if) noexcept {
  TaskSlot* me = self_or_implicit();
  if (!me) return nullptr;
  TaskSlot* src = nullptr;
  if (from && !(src = task_of(from))) return nullptr;
  Layout& l = L();
  ShmMutex& lock = l.header.msg_lock;
  lock.lock();
  for (std::uint32_t i = me->senders_head; i != kNone; i = l.tasks[i].next) {
    TaskSlot& s = l.tasks[i];
    if (src && &s != src) continue;
    dequeue(l, me->senders_head, s);
    if (msg) *msg = static_cast<unsigned long>(s.send_msg);
    if (s.send_rpc) {
      s.msg_state = 2;  // stays blocked until rt_return
    } else {
      s.msg_state = 0;
      grant(s, Wake::ok);
    }
    lock.unlock();
    return &s;
  }
  if (only_if || passed(deadline)) {
    lock.unlock();
    return nullptr;
  }
  prepare_park(*me);
  me->recv_waiting = 1;
  me->recv_filter = src ? src->index : kNone;
  const Wake w = park(lock, *me, deadline);
  TaskSlot* r = nullptr;
  if (w == Wake::ok) {
    r = &l.tasks[me->recv_from];
    if (msg) *msg = static_cast<unsigned long>(me->recv_msg);
  }
  me->recv_waiting = 0;
  lock.unlock();
  return r;
}

}  // namespace
}  // namespace reflex::rtai

using namespace reflex;
using namespace reflex::rtai;

extern "C" {

SEM* rt_typed_sem_init(unsigned long name, int value, int type) {
  Layout* l = layout();
  if (!l) return nullptr;
  SemObj* found = nullptr;
  l->header.registry_lock.lock();
  if (!name_in_use(*l, name)) {
    for (auto& s : l->sems) {
      if (s.state.load() == 0) {
        s.lock.lock();
        s.name = name;
        sem_reset(s, value, type);
        s.state.store(1, std::memory_order_release);
        s.lock.unlock();
        found = &s;
        break;
      }
    }
  }
  l->header.registry_lock.unlock();
  return reinterpret_cast<SEM*>(found);
}

SEM* rt_sem_init(unsigned long name, int value) { return rt_typed_sem_init(name, value, CNT_SEM); }

int rt_sem_delete(SEM* sem) {
  SemObj* s = sem_of(sem);
  Layout* l = layout();
  if (!s || !l || s->state.load() != 1) return RTE_OBJINV;
  l->header.registry_lock.lock();
  sem_kill(*s);
  l->header.registry_lock.unlock();
  return 0;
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

MBX* rt_mbx_init(unsigned long name, int size) {
  Layout* l = layout();
  if (!l || size <= 0) return nullptr;
  const std::uint64_t want = (static_cast<std::uint64_t>(size) + 63) & ~std::uint64_t{63};
  MbxObj* found = nullptr;
  l->header.registry_lock.lock();
  if (!name_in_use(*l, name)) {
    // First fit in the arena between the buffers of live mailboxes.
    std::uint64_t off = 0;
    for (bool moved = true; moved;) {
      moved = false;
      for (auto& m : l->mbx) {
        if (m.state.load() != 1) continue;
        const std::uint64_t a = m.offset, b = m.offset + ((m.size + 63ull) & ~63ull);
        if (off < b && a < off + want) {
          off = b;
          moved = true;
        }
      }
    }
    if (off + want <= kArenaBytes) {
      for (auto& m : l->mbx) {
        if (m.state.load() == 0) {
          m.lock.lock();
          m.name = name;
          m.offset = off;
          m.size = static_cast<std::uint32_t>(size);
          m.rd = m.avail = 0;
          m.space_waiter = m.data_waiter = kNone;
          for (SemObj* s : {&m.sndsem, &m.rcvsem}) {
            s->lock.lock();
            sem_reset(*s, 1, BIN_SEM);
            s->state.store(1, std::memory_order_release);
            s->lock.unlock();
          }
          m.state.store(1, std::memory_order_release);
          m.lock.unlock();
          found = &m;
          break;
        }
      }
    } else {
      warn_once("arena", "rt_mbx_init: the mailbox arena (1 MiB per namespace) is full");
    }
  }
  l->header.registry_lock.unlock();
  return reinterpret_cast<MBX*>(found);
}

int rt_mbx_delete(MBX* mbx) {
  MbxObj* m = mbx_of(mbx);
  Layout* l = layout();
  if (!m || !l || m->state.load() != 1) return RTE_OBJINV;
  l->header.registry_lock.lock();
  m->lock.lock();
  m->state.store(0, std::memory_order_release);
  wake_one(*l, m->space_waiter);
  wake_one(*l, m->data_waiter);
  m->lock.unlock();
  sem_kill(m->sndsem);
  sem_kill(m->rcvsem);
  l->header.registry_lock.unlock();
  return 0;
}

int rt_mbx_send(MBX* m, void* msg, int n) { return mbx_xfer(m, msg, n, std::nullopt, Mode::block, true); }
int rt_mbx_send_wp(MBX* m, void* msg, int n) { return mbx_xfer(m, msg, n, std::nullopt, Mode::wp, true); }
int rt_mbx_send_if(MBX* m, void* msg, int n) { return mbx_xfer(m, msg, n, std::nullopt, Mode::only_if, true); }
int rt_mbx_send_until(MBX* m, void* msg, int n, RTIME t) { return mbx_xfer(m, msg, n, until(t), Mode::block, true); }
int rt_mbx_send_timed(MBX* m, void* msg, int n, RTIME d) { return mbx_xfer(m, msg, n, after(d), Mode::block, true); }
int rt_mbx_receive(MBX* m, void* msg, int n) { return mbx_xfer(m, msg, n, std::nullopt, Mode::block, false); }
int rt_mbx_receive_wp(MBX* m, void* msg, int n) { return mbx_xfer(m, msg, n, std::nullopt, Mode::wp, false); }
int rt_mbx_receive_if(MBX* m, void* msg, int n) { return mbx_xfer(m, msg, n, std::nullopt, Mode::only_if, false); }
int rt_mbx_receive_until(MBX* m, void* msg, int n, RTIME t) { return mbx_xfer(m, msg, n, until(t), Mode::block, false); }
int rt_mbx_receive_timed(MBX* m, void* msg, int n, RTIME d) { return mbx_xfer(m, msg, n, after(d), Mode::block, false); }

int rt_mbx_ovrwr_send(MBX* mbx, void* msg, int msg_size) {
  MbxObj* mp = mbx_of(mbx);
  if (!mp || mp->state.load() != 1 || msg_size < 0 || (!msg && msg_size > 0)) return RTE_OBJINV;
  MbxObj& m = *mp;
  Layout& l = *layout();
  const int tr = sem_wait(m.sndsem, std::nullopt, true);
  if (tr <= 0 || tr >= RTE_LOWERR) return msg_size;  // a blocking sender holds the turn
  auto* p = static_cast<const char*>(msg);
  auto n = static_cast<std::uint32_t>(msg_size);
  m.lock.lock();
  if (n >= m.size) {  // only the newest `size` bytes can survive
    p += n - m.size;
    n = m.size;
    m.rd = 0;
    m.avail = 0;
  } else if (m.size - m.avail < n) {  // drop the oldest bytes
    const std::uint32_t drop = n - (m.size - m.avail);
    m.rd = (m.rd + drop) % m.size;
    m.avail -= drop;
  }
  put(l, m, p, n);
  wake_one(l, m.data_waiter);
  m.lock.unlock();
  sem_signal(m.sndsem);
  return 0;
}

RT_TASK* rt_send(RT_TASK* t, unsigned long msg) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, msg, std::nullopt, false, false, nullptr));
}
RT_TASK* rt_send_if(RT_TASK* t, unsigned long msg) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, msg, std::nullopt, true, false, nullptr));
}
RT_TASK* rt_send_until(RT_TASK* t, unsigned long msg, RTIME time) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, msg, until(time), false, false, nullptr));
}
RT_TASK* rt_send_timed(RT_TASK* t, unsigned long msg, RTIME delay) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, msg, after(delay), false, false, nullptr));
}
RT_TASK* rt_receive(RT_TASK* t, unsigned long* msg) {
  return reinterpret_cast<RT_TASK*>(msg_receive(t, msg, std::nullopt, false));
}
RT_TASK* rt_receive_if(RT_TASK* t, unsigned long* msg) {
  return reinterpret_cast<RT_TASK*>(msg_receive(t, msg, std::nullopt, true));
}
RT_TASK* rt_receive_until(RT_TASK* t, unsigned long* msg, RTIME time) {
  return reinterpret_cast<RT_TASK*>(msg_receive(t, msg, until(time), false));
}
RT_TASK* rt_receive_timed(RT_TASK* t, unsigned long* msg, RTIME delay) {
  return reinterpret_cast<RT_TASK*>(msg_receive(t, msg, after(delay), false));
}
RT_TASK* rt_rpc(RT_TASK* t, unsigned long to_do, unsigned long* result) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, to_do, std::nullopt, false, true, result));
}
RT_TASK* rt_rpc_if(RT_TASK* t, unsigned long to_do, unsigned long* result) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, to_do, std::nullopt, true, true, result));
}
RT_TASK* rt_rpc_timed(RT_TASK* t, unsigned long to_do, unsigned long* result, RTIME delay) {
  return reinterpret_cast<RT_TASK*>(msg_send(t, to_do, after(delay), false, true, result));
}

RT_TASK* rt_return(RT_TASK* task, unsigned long result) {
  TaskSlot* t = task_of(task);
  TaskSlot* me = self();
  if (!t || !me) return nullptr;
  Layout& l = *layout();
  l.header.msg_lock.lock();
  TaskSlot* r = nullptr;
  if (t->msg_state == 2 && t->send_to == me->index) {
    t->reply = result;
    t->msg_state = 0;
    grant(*t, Wake::ok);
    r = t;
  }
  l.header.msg_lock.unlock();
  return reinterpret_cast<RT_TASK*>(r);
}

int rt_isrpc(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  TaskSlot* me = self();
  if (!t || !me) return 0;
  Layout& l = *layout();
  l.header.msg_lock.lock();
  const int r = (t->msg_state == 2 && t->send_to == me->index) ? 1 : 0;
  l.header.msg_lock.unlock();
  return r;
}

}  // extern "C"
