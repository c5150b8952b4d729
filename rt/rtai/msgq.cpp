// RTAI's message queues (rtai_tbx.h: RT_MSGQ, and the TBX typed mailboxes RTAI defines on them),
// built from what the rest of this RTAI provides, the way RTAI builds them: the queue is a named shm
// block (a header, `nmsg` message slots of `msg_size` bytes, and a pool for larger messages), and
// RTAI semaphores named after the queue do all the blocking — `senders` and `receivers` (resource
// semaphores: one sender and one receiver at a time inside), `freslots` (free slots) and `received`
// (queued messages); a broadcast gathers the receivers it reaches at a barrier semaphore. So waits
// are priority-ordered, end with RTE_UNBLKD on a signal, and follow deletion and dead processes
// exactly as the semaphores do. Offsets, never pointers, inside the block: every process maps it
// at its own address.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_shm.h"
#include "rt/rtai/include/rtai_tbx.h"

namespace reflex::rtai {
namespace {

constexpr std::uint32_t kEnd = 0xFFFFFFFFu;
constexpr std::uint32_t kLaying = 1;
constexpr std::uint32_t kReady = 0x5147534du;  // "MSGQ"
constexpr std::uint64_t kAlign = 16;
constexpr std::uint64_t kPoolBase = 64 * 1024;  // pool bytes besides nmsg * kPoolPerMsg
constexpr std::uint64_t kPoolPerMsg = 256;

enum Role { kReceivers, kSenders, kReceived, kFreeSlots, kBroadcast, kRoles };

struct Msg {
  std::int32_t size;
  std::int32_t priority;
  std::int32_t broadcast;  // receivers still to take it (a broadcast), else 0
  std::uint32_t next;      // slot of the next queued message, kEnd
  std::uint64_t pooled;    // offset of its body in the block when in the pool, 0: in its slot
};

struct Queue {
  std::atomic<std::uint32_t> ready;  // kReady once laid out
  std::int32_t nmsg;
  std::int32_t fastsize;  // bytes of a slot: larger messages go to the pool
  std::atomic<std::int32_t> opens;   // rt_msgq_init calls not yet deleted, all processes
  std::uint64_t name;
  ShmMutex lock;  // the list of queued messages and the free slots
  std::uint32_t first;  // the most urgent queued message, kEnd
  std::uint32_t nfree;  // entries of the free-slot stack
  std::uint64_t sem_name[kRoles];
  std::uint64_t msgs_off, free_off, slots_off, pool_off, pool_size;
};

std::uint64_t align(std::uint64_t n) { return (n + kAlign - 1) & ~(kAlign - 1); }
char* base(Queue& q) { return reinterpret_cast<char*>(&q); }
Msg* msgs(Queue& q) { return reinterpret_cast<Msg*>(base(q) + q.msgs_off); }
std::uint32_t* free_stack(Queue& q) { return reinterpret_cast<std::uint32_t*>(base(q) + q.free_off); }
char* slot(Queue& q, std::uint32_t i) {
  return base(q) + q.slots_off + std::uint64_t{i} * align(static_cast<std::uint64_t>(q.fastsize));
}
char* body(Queue& q, std::uint32_t i) {
  const Msg& m = msgs(q)[i];
  return m.pooled ? base(q) + m.pooled : slot(q, i);
}

Queue* queue_of(RT_MSGQ* h) {
  auto* q = reinterpret_cast<Queue*>(h);
  return q && q->ready.load(std::memory_order_acquire) == kReady ? q : nullptr;
}

// The semaphores' names: the queue's name tagged in the top byte (nam2num names use 32 bits).
std::uint64_t sem_name(std::uint64_t queue, int role) {
  return (std::uint64_t{0xB0u + static_cast<unsigned>(role)} << 56) | (queue & 0x00FFFFFFFFFFFFFFull);
}

// Per process: the queues' semaphore handles, looked up once (rt_get_adr scans the registry).
struct Cached {
  std::atomic<const Queue*> q{nullptr};
  std::atomic<SEM*> s[kBroadcast]{};
};
Cached g_cache[64];
std::mutex g_cache_mutex;

bool live(SEM* s, std::uint64_t name) {
  const SemObj* o = sem_of(s);
  return o && o->name == name;
}

SEM* sem(const Queue& q, int role) {
  if (role == kBroadcast) return static_cast<SEM*>(rt_get_adr(q.sem_name[kBroadcast]));  // remade per broadcast
  for (auto& c : g_cache)
    if (c.q.load(std::memory_order_acquire) == &q) {
      SEM* s = c.s[role].load(std::memory_order_relaxed);
      if (live(s, q.sem_name[role])) return s;
      break;
    }
  // First use in this process (or the semaphores were made again): look them up.
  std::lock_guard<std::mutex> g(g_cache_mutex);
  Cached* slot_for = nullptr;
  for (auto& c : g_cache) {
    const Queue* cq = c.q.load(std::memory_order_relaxed);
    if (cq == &q) slot_for = &c;
    if (!slot_for && cq == nullptr) slot_for = &c;
  }
  SEM* found = static_cast<SEM*>(rt_get_adr(q.sem_name[role]));
  if (slot_for) {
    for (int k = 0; k < kBroadcast; ++k) slot_for->s[k].store(static_cast<SEM*>(rt_get_adr(q.sem_name[k])));
    slot_for->q.store(&q, std::memory_order_release);
  }
  return found;
}

void forget(const Queue& q) {
  std::lock_guard<std::mutex> g(g_cache_mutex);
  for (auto& c : g_cache)
    if (c.q.load(std::memory_order_relaxed) == &q) c.q.store(nullptr, std::memory_order_release);
}

enum class Mode { block, only_if, until };

int take(const Queue& q, int role, Mode m, RTIME until) {
  SEM* s = sem(q, role);
  if (!s) return RTE_OBJREM;  // deleted, or its creator died
  switch (m) {
    case Mode::only_if: return rt_sem_wait_if(s);
    case Mode::until: return rt_sem_wait_until(s, until);
    case Mode::block: break;
  }
  return rt_sem_wait(s);
}
bool failed(int rc, Mode m) { return rc >= RTE_LOWERR || (m == Mode::only_if && rc <= 0); }
void give(const Queue& q, int role) {
  if (SEM* s = sem(q, role)) rt_sem_signal(s);
}

// Take the side's turn (`turn`: senders or receivers, one at a time) and then what it needs
// (`need`: a free slot or a message). nullopt when both are held; else what the call returns
// (RTAI: the untransferred size for a _if call that would block, the error otherwise), with the
// turn given back unless the queue was deleted while we waited (its block may be unmapped).
std::optional<int> enter(const Queue& q, int turn, int need, Mode mode, RTIME until, int size) {
  int rc = take(q, turn, mode, until);
  if (!failed(rc, mode)) {
    rc = take(q, need, mode, until);
    if (!failed(rc, mode)) return std::nullopt;
    if (rc == RTE_OBJREM) return rc;
    give(q, turn);
  }
  return mode == Mode::only_if && rc < RTE_LOWERR ? size : rc;
}

// Queue a message (the caller holds `senders` and one free slot). 0, or -ENOMEM if the pool is full.
int put(Queue& q, const void* msg, int size, int prio, int broadcast) {
  q.lock.lock();
  const std::uint32_t i = q.nfree > 0 ? free_stack(q)[--q.nfree] : kEnd;
  q.lock.unlock();
  if (i == kEnd) return -ENOMEM;  // cannot happen while freslots counts the slots
  Msg& m = msgs(q)[i];
  m.pooled = 0;
  if (size > q.fastsize) {
    void* p = block_heap_alloc(base(q) + q.pool_off, static_cast<std::uint64_t>(size));
    if (!p) {
      q.lock.lock();
      free_stack(q)[q.nfree++] = i;
      q.lock.unlock();
      return -ENOMEM;
    }
    m.pooled = static_cast<std::uint64_t>(static_cast<char*>(p) - base(q));
  }
  if (size > 0) std::memcpy(body(q, i), msg, static_cast<std::size_t>(size));
  m.size = size;
  m.priority = prio;
  m.broadcast = broadcast;
  q.lock.lock();  // behind the messages of the same or a more urgent priority
  std::uint32_t prev = kEnd, cur = q.first;
  while (cur != kEnd && msgs(q)[cur].priority <= prio) {
    prev = cur;
    cur = msgs(q)[cur].next;
  }
  m.next = cur;
  (prev == kEnd ? q.first : msgs(q)[prev].next) = i;
  q.lock.unlock();
  return 0;
}

// Take message `i` off the list and free its slot.
void release(Queue& q, std::uint32_t i) {
  q.lock.lock();
  for (std::uint32_t* at = &q.first; *at != kEnd; at = &msgs(q)[*at].next)
    if (*at == i) {
      *at = msgs(q)[i].next;
      break;
    }
  if (msgs(q)[i].pooled) block_heap_free(base(q) + q.pool_off, base(q) + msgs(q)[i].pooled);
  free_stack(q)[q.nfree++] = i;
  q.lock.unlock();
}

int send(RT_MSGQ* h, void* msg, int size, int prio, Mode mode, RTIME until) {
  Queue* q = queue_of(h);
  if (!q) return RTE_OBJINV;
  if (size < 0) size = 0;
  if (const auto out = enter(*q, kSenders, kFreeSlots, mode, until, size)) return *out;
  const int rc = put(*q, msg, size, prio, 0);
  if (rc == 0) give(*q, kReceived);
  else give(*q, kFreeSlots);
  give(*q, kSenders);
  return rc;
}

int receive(RT_MSGQ* h, void* msg, int size, int* prio, Mode mode, RTIME until) {
  Queue* q = queue_of(h);
  if (!q) return RTE_OBJINV;
  if (size < 0) size = 0;
  if (const auto out = enter(*q, kReceivers, kReceived, mode, until, size)) return *out;
  q->lock.lock();  // holding `receivers` and a `received` count: the first message is ours
  const std::uint32_t i = q->first;
  bool broadcast = false, last = true;
  if (i != kEnd && msgs(*q)[i].broadcast > 0) {
    broadcast = true;
    last = --msgs(*q)[i].broadcast == 0;
  }
  q->lock.unlock();
  if (i == kEnd) {  // cannot happen while `received` counts the messages
    give(*q, kReceivers);
    return size;
  }
  const int n = msgs(*q)[i].size < size ? msgs(*q)[i].size : size;
  if (n > 0) std::memcpy(msg, body(*q, i), static_cast<std::size_t>(n));
  if (prio) *prio = msgs(*q)[i].priority;
  if (broadcast && !last) {  // let the next receiver of the broadcast in, then wait for all of them
    give(*q, kReceived);
    give(*q, kReceivers);
    if (SEM* b = sem(*q, kBroadcast)) rt_sem_wait_barrier(b);
    return size - n;
  }
  if (broadcast)
    if (SEM* b = sem(*q, kBroadcast)) rt_sem_wait_barrier(b);
  release(*q, i);
  give(*q, kFreeSlots);
  give(*q, kReceivers);
  return size - n;
}

int broadcast(RT_MSGQ* h, void* msg, int size, int prio, Mode mode, RTIME until) {
  Queue* q = queue_of(h);
  if (!q) return RTE_OBJINV;
  if (size < 0) size = 0;
  int rc = take(*q, kSenders, mode, until);
  if (failed(rc, mode)) return mode == Mode::only_if && rc < RTE_LOWERR ? 0 : rc;
  SEM* received = sem(*q, kReceived);
  SEM* receivers = sem(*q, kReceivers);
  if (!received || !receivers || rt_sem_count(received) >= 0) {  // nobody is waiting: nothing to do
    give(*q, kSenders);
    return 0;
  }
  rc = take(*q, kFreeSlots, mode, until);
  if (failed(rc, mode)) {
    if (rc == RTE_OBJREM) return rc;  // deleted while waiting: the block may be unmapped now
    give(*q, kSenders);
    return mode == Mode::only_if && rc < RTE_LOWERR ? 0 : rc;
  }
  // Every receiver now waiting: one on `received` (holding `receivers`), the others on `receivers`.
  const int reached = -(rt_sem_count(received) + rt_sem_count(receivers));
  if (reached <= 0) {
    give(*q, kFreeSlots);
    give(*q, kSenders);
    return 0;
  }
  if (SEM* old = sem(*q, kBroadcast)) rt_sem_delete(old);
  SEM* barrier = rt_typed_sem_init(q->sem_name[kBroadcast], reached + 1, CNT_SEM);
  rc = barrier ? put(*q, msg, size, prio, reached) : -ENOMEM;
  if (rc != 0) {
    give(*q, kFreeSlots);
    give(*q, kSenders);
    return rc;
  }
  give(*q, kReceived);
  rt_sem_wait_barrier(barrier);
  give(*q, kSenders);
  return reached;
}

Queue* lay_out(void* block, std::uint64_t name, int nmsg, int msg_size, std::uint64_t total) {
  auto* q = static_cast<Queue*>(block);
  std::uint32_t expect = 0;
  if (!q->ready.compare_exchange_strong(expect, kLaying, std::memory_order_acq_rel)) {
    // Another caller lays it out (or did): wait for it (init-only path).
    for (int i = 0; i < 2000 && q->ready.load(std::memory_order_acquire) != kReady; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return q->ready.load(std::memory_order_acquire) == kReady ? q : nullptr;
  }
  q->nmsg = nmsg;
  q->fastsize = msg_size;
  q->name = name;
  q->lock.init(true);
  q->first = kEnd;
  q->msgs_off = align(sizeof(Queue));
  q->free_off = align(q->msgs_off + sizeof(Msg) * static_cast<std::uint64_t>(nmsg));
  q->slots_off = align(q->free_off + sizeof(std::uint32_t) * static_cast<std::uint64_t>(nmsg));
  q->pool_off = align(q->slots_off + align(static_cast<std::uint64_t>(msg_size)) * static_cast<std::uint64_t>(nmsg));
  q->pool_size = total - q->pool_off;
  block_heap_init(base(*q) + q->pool_off, q->pool_size);
  for (int i = 0; i < nmsg; ++i) free_stack(*q)[i] = static_cast<std::uint32_t>(nmsg - 1 - i);
  q->nfree = static_cast<std::uint32_t>(nmsg);
  for (int k = 0; k < kRoles; ++k) q->sem_name[k] = sem_name(name, k);
  const bool ok = rt_typed_sem_init(q->sem_name[kReceivers], 1, RES_SEM) &&
                  rt_typed_sem_init(q->sem_name[kSenders], 1, RES_SEM) &&
                  rt_typed_sem_init(q->sem_name[kReceived], 0, CNT_SEM) &&
                  rt_typed_sem_init(q->sem_name[kFreeSlots], nmsg, CNT_SEM);
  if (!ok) {
    warn_once("msgq-sems", "rt_msgq_init: no semaphore left for the queue (REFLEX_RTAI_MAX_SEMS raises the limit)");
    for (int k = 0; k < kBroadcast; ++k)
      if (SEM* s = static_cast<SEM*>(rt_get_adr(q->sem_name[k]))) rt_sem_delete(s);
    q->ready.store(0, std::memory_order_release);
    return nullptr;
  }
  q->ready.store(kReady, std::memory_order_release);
  return q;
}

std::atomic<std::uint32_t> g_anonymous{0};

}  // namespace
}  // namespace reflex::rtai

using namespace reflex::rtai;

extern "C" {

RT_MSGQ* rt_msgq_init(unsigned long name, int nmsg, int msg_size) {
  if (nmsg <= 0 || msg_size < 0) return nullptr;
  if (name == 0)  // RTAI registers every queue under a name: give an unnamed one its own
    name = (0xAFul << 56) | (static_cast<unsigned long>(my_pid()) << 20) | (g_anonymous.fetch_add(1) & 0xFFFFF);
  const std::uint64_t slots = align(sizeof(Queue)) + align(sizeof(Msg) * static_cast<std::uint64_t>(nmsg)) +
                              align(4 * static_cast<std::uint64_t>(nmsg)) +
                              align(static_cast<std::uint64_t>(msg_size)) * static_cast<std::uint64_t>(nmsg);
  const std::uint64_t total = slots + kPoolBase + kPoolPerMsg * static_cast<std::uint64_t>(nmsg);
  if (total > 0x7FFFFFFF) return nullptr;
  void* block = rt_shm_alloc(name, static_cast<int>(total), USE_VMALLOC);
  if (!block) return nullptr;
  Queue* q = lay_out(block, name, nmsg, msg_size, total);
  if (!q) {
    rt_shm_free(name);
    return nullptr;
  }
  q->opens.fetch_add(1, std::memory_order_acq_rel);
  return reinterpret_cast<RT_MSGQ*>(q);
}

RT_MSGQ* rt_named_msgq_init(const char* name, int nmsg, int size) {
  return name ? rt_msgq_init(nam2num(name), nmsg, size) : nullptr;
}

int rt_msgq_delete(RT_MSGQ* h) {
  Queue* q = queue_of(h);
  if (!q) return -EFAULT;
  const std::uint64_t name = q->name;
  if (q->opens.fetch_sub(1, std::memory_order_acq_rel) <= 1) {  // the last: the queue goes
    q->ready.store(kLaying, std::memory_order_release);  // handles elsewhere answer RTE_OBJINV now
    for (int k = 0; k < kRoles; ++k)  // waiters return RTE_OBJREM
      if (SEM* s = static_cast<SEM*>(rt_get_adr(q->sem_name[k]))) rt_sem_delete(s);
    q->ready.store(0, std::memory_order_release);  // a new rt_msgq_init of the name lays it out again
  }
  forget(*q);
  rt_shm_free(name);
  return 0;
}

int rt_named_msgq_delete(RT_MSGQ* msgq) { return rt_msgq_delete(msgq); }

int rt_msg_send(RT_MSGQ* q, void* msg, int size, int prio) { return send(q, msg, size, prio, Mode::block, 0); }
int rt_msg_send_if(RT_MSGQ* q, void* msg, int size, int prio) { return send(q, msg, size, prio, Mode::only_if, 0); }
int rt_msg_send_until(RT_MSGQ* q, void* msg, int size, int prio, RTIME until) {
  return send(q, msg, size, prio, Mode::until, until);
}
int rt_msg_send_timed(RT_MSGQ* q, void* msg, int size, int prio, RTIME delay) {
  return send(q, msg, size, prio, Mode::until, rt_get_time() + delay);
}

int rt_msg_receive(RT_MSGQ* q, void* msg, int size, int* prio) { return receive(q, msg, size, prio, Mode::block, 0); }
int rt_msg_receive_if(RT_MSGQ* q, void* msg, int size, int* prio) {
  return receive(q, msg, size, prio, Mode::only_if, 0);
}
int rt_msg_receive_until(RT_MSGQ* q, void* msg, int size, int* prio, RTIME until) {
  return receive(q, msg, size, prio, Mode::until, until);
}
int rt_msg_receive_timed(RT_MSGQ* q, void* msg, int size, int* prio, RTIME delay) {
  return receive(q, msg, size, prio, Mode::until, rt_get_time() + delay);
}

int rt_msg_evdrp(RT_MSGQ* h, void* msg, int size, int* prio) {
  Queue* q = queue_of(h);
  if (!q) return RTE_OBJINV;
  q->lock.lock();
  const std::uint32_t i = q->first;
  if (i != kEnd) {
    const int n = msgs(*q)[i].size < size ? msgs(*q)[i].size : size;
    if (n > 0) std::memcpy(msg, body(*q, i), static_cast<std::size_t>(n));
    if (prio) *prio = msgs(*q)[i].priority;
  }
  q->lock.unlock();
  return i == kEnd ? size : 0;
}

int rt_msg_broadcast(RT_MSGQ* q, void* msg, int size, int prio) { return broadcast(q, msg, size, prio, Mode::block, 0); }
int rt_msg_broadcast_if(RT_MSGQ* q, void* msg, int size, int prio) {
  return broadcast(q, msg, size, prio, Mode::only_if, 0);
}
int rt_msg_broadcast_until(RT_MSGQ* q, void* msg, int size, int prio, RTIME until) {
  return broadcast(q, msg, size, prio, Mode::until, until);
}
int rt_msg_broadcast_timed(RT_MSGQ* q, void* msg, int size, int prio, RTIME delay) {
  return broadcast(q, msg, size, prio, Mode::until, rt_get_time() + delay);
}

}  // extern "C"
