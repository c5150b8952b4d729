// RTAI mailboxes over the shm registry: a byte ring in the namespace's arena, one send turn and one
// receive turn (internal semaphores, so senders/receivers queue by priority and messages never
// interleave). Return values follow RTAI's NEWERR scheme (base/ipc/mbx): the bytes not transferred,
// or RTE_TIMOUT / RTE_UNBLKD / RTE_OBJREM / RTE_OBJINV.
#include <cerrno>
#include <cstring>
#include <optional>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_mbx.h"

namespace reflex::rtai {

namespace {

enum class Mode { block, wp, only_if };

std::uint32_t put(Registry& r, MbxObj& m, const char* src, std::uint32_t n) noexcept {
  const std::uint32_t room = m.size - m.avail;
  const std::uint32_t k = n < room ? n : room;
  std::byte* buf = r.arena + m.offset;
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

std::uint32_t peek(Registry& r, const MbxObj& m, char* dst, std::uint32_t n) noexcept {
  const std::uint32_t k = n < m.avail ? n : m.avail;
  const std::byte* buf = r.arena + m.offset;
  std::uint32_t rd = m.rd;
  for (std::uint32_t done = 0; done < k;) {
    const std::uint32_t chunk = (k - done) < (m.size - rd) ? (k - done) : (m.size - rd);
    std::memcpy(dst + done, buf + rd, chunk);
    done += chunk;
    rd = (rd + chunk) % m.size;
  }
  return k;
}

std::uint32_t get(Registry& r, MbxObj& m, char* dst, std::uint32_t n) noexcept {
  const std::uint32_t k = peek(r, m, dst, n);
  m.rd = (m.rd + k) % m.size;
  m.avail -= k;
  return k;
}

void wake_waiter(Registry& r, std::uint32_t& waiter, Wake w) noexcept {
  if (waiter != kNone) {
    grant(r.tasks[waiter], w);
    waiter = kNone;
  }
}

int wake_code(Wake w) noexcept {
  return w == Wake::timeout ? RTE_TIMOUT : w == Wake::removed ? RTE_OBJREM : w == Wake::unblocked ? RTE_UNBLKD : 0;
}

// Move bytes while holding the turn; blocking modes wait for room (sending) or bytes (receiving).
int transfer(Registry& r, MbxObj& m, char* p, std::uint32_t rem, std::optional<TimePoint> deadline, Mode mode,
             bool sending, TaskSlot& me) noexcept {
  int rc = 0;
  m.lock.lock();
  for (;;) {
    if (m.state.load(std::memory_order_relaxed) != 1) {
      rc = RTE_OBJREM;
      break;
    }
    if (mode == Mode::only_if && (sending ? m.size - m.avail : m.avail) < rem) break;
    const std::uint32_t k = sending ? put(r, m, p, rem) : get(r, m, p, rem);
    p += k;
    rem -= k;
    if (k) wake_waiter(r, sending ? m.data_waiter : m.space_waiter, Wake::ok);
    if (rem == 0 || mode != Mode::block) break;
    if (deadline && monotonic_now() >= *deadline) {
      rc = RTE_TIMOUT;
      break;
    }
    std::uint32_t& waiter = sending ? m.space_waiter : m.data_waiter;
    prepare_park(me, sending ? WaitKind::mbx_space : WaitKind::mbx_data, m.index);
    waiter = me.index;
    const Wake w = park(m.lock, me, deadline, true);
    if (w != Wake::ok) {
      if (waiter == me.index) waiter = kNone;
      me.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
      rc = wake_code(w);
      break;
    }
  }
  m.lock.unlock();
  poll_notify(r);
  return rc != 0 ? rc : static_cast<int>(rem);
}

int mbx_xfer(MBX* h, void* msg, int msg_size, std::optional<TimePoint> deadline, Mode mode, bool sending) noexcept {
  MbxObj* mp = mbx_of(h);
  Registry* rp = registry_if_open();
  if (!mp || !rp || msg_size < 0 || (!msg && msg_size > 0)) return RTE_OBJINV;
  MbxObj& m = *mp;
  TaskSlot* me = self_or_implicit();
  if (!me) return RTE_OBJINV;
  SemObj& turn = sending ? m.sndsem : m.rcvsem;
  const int tr = sem_wait(turn, mode == Mode::block ? deadline : std::nullopt, mode != Mode::block);
  if (mode == Mode::block && tr >= RTE_LOWERR) return tr;  // timeout, signal, deleted while queued
  if (mode != Mode::block && (tr <= 0 || tr >= RTE_LOWERR)) return tr == RTE_OBJINV ? RTE_OBJINV : msg_size;
  const int rc = transfer(*rp, m, static_cast<char*>(msg), static_cast<std::uint32_t>(msg_size), deadline, mode, sending, *me);
  sem_signal(turn);
  return rc;
}

std::optional<TimePoint> until(RTIME time) noexcept { return deadline_at(time); }
std::optional<TimePoint> after(RTIME delay) noexcept { return deadline_after(delay); }

// First fit in the arena between the buffers of live mailboxes (registry_lock held).
bool arena_place(Registry& r, std::uint64_t want, std::uint64_t& off) noexcept {
  off = 0;
  for (bool moved = true; moved;) {
    moved = false;
    for (std::uint32_t i = 0; i < r.lim.mbx; ++i) {
      const MbxObj& m = r.mbx[i];
      if (m.state.load(std::memory_order_relaxed) != 1) continue;
      const std::uint64_t a = m.offset, b = m.offset + ((m.size + 63ull) & ~63ull);
      if (off < b && a < off + want) {
        off = b;
        moved = true;
      }
    }
  }
  return off + want <= r.lim.arena_bytes;
}

MBX* mbx_create(unsigned long name, int size, int qtype, bool named) noexcept {
  Registry* r = registry();
  if (!r || size <= 0) return nullptr;
  if (name != 0) free_dead_holder(*r, name);
  MbxObj* found = nullptr;
  r->h->registry_lock.lock();
  if (name == 0) name = MAX_NAM2NUM + r->h->anon_names.fetch_add(1);
  if (named) {
    for (std::uint32_t i = 0; i < r->lim.mbx && !found; ++i) {
      MbxObj& m = r->mbx[i];
      if (m.state.load(std::memory_order_relaxed) == 1 && m.name == name && m.named_refs > 0) {
        ++m.named_refs;
        found = &m;
      }
    }
  }
  std::uint64_t off = 0;
  if (!found && !name_in_use(*r, name)) {
    if (!arena_place(*r, (static_cast<std::uint64_t>(size) + 63) & ~std::uint64_t{63}, off)) {
      warn_once("arena", "rt_mbx_init: the mailbox arena is full (REFLEX_RTAI_MBX_ARENA sets its size in bytes)");
    } else {
      const Creator me = this_creator();
      // RTAI: the turns are typed by the mailbox's queueing: FIFO_Q, PRIO_Q or RES_Q (resource).
      const int turn_type = (qtype & 3) ? qtype : (BIN_SEM | qtype);
      for (std::uint32_t i = 0; i < r->lim.mbx; ++i) {
        MbxObj& m = r->mbx[i];
        if (m.state.load(std::memory_order_relaxed) != 0) continue;
        m.lock.lock();
        m.name = name;
        m.creator = me;
        m.named_refs = named ? 1 : 0;
        m.offset = off;
        m.size = static_cast<std::uint32_t>(size);
        m.rd = m.avail = 0;
        m.space_waiter = m.data_waiter = kNone;
        for (SemObj* s : {&m.sndsem, &m.rcvsem}) {
          s->lock.lock();
          sem_reset(*s, 1, turn_type);
          s->turn = 1;
          s->is_bits = 0;
          s->creator = me;
          s->state.store(1, std::memory_order_release);
          s->lock.unlock();
        }
        m.state.store(1, std::memory_order_release);
        m.lock.unlock();
        found = &m;
        break;
      }
      if (!found) warn_once("mbx-full", "rt_mbx_init: every mailbox slot is in use (REFLEX_RTAI_MAX_MBX raises the limit)");
    }
  }
  r->h->registry_lock.unlock();
  return reinterpret_cast<MBX*>(found);
}

}  // namespace

void mbx_kill(Registry& r, MbxObj& m) noexcept {
  m.lock.lock();
  m.state.store(0, std::memory_order_release);
  m.name = 0;
  wake_waiter(r, m.space_waiter, Wake::removed);
  wake_waiter(r, m.data_waiter, Wake::removed);
  m.lock.unlock();
  sem_kill(r, m.sndsem);
  sem_kill(r, m.rcvsem);
}

}  // namespace reflex::rtai

using namespace reflex;
using namespace reflex::rtai;

extern "C" {

MBX* rt_typed_mbx_init(unsigned long name, int size, int qtype) { return mbx_create(name, size, qtype, false); }
MBX* rt_mbx_init(unsigned long name, int size) { return rt_typed_mbx_init(name, size, FIFO_Q); }
MBX* rt_typed_named_mbx_init(const char* name, int size, int qtype) {
  return name ? mbx_create(nam2num(name), size, qtype, true) : nullptr;
}
MBX* rt_named_mbx_init(const char* name, int size) { return rt_typed_named_mbx_init(name, size, FIFO_Q); }

int rt_mbx_delete(MBX* mbx) {
  MbxObj* m = mbx_of(mbx);
  Registry* r = registry_if_open();
  if (!m || !r) return -EFAULT;  // RTAI LXRT: -EFAULT for what is no mailbox
  r->h->registry_lock.lock();
  if (m->state.load(std::memory_order_relaxed) == 1) mbx_kill(*r, *m);
  r->h->registry_lock.unlock();
  return 0;
}

int rt_named_mbx_delete(MBX* mbx) {
  MbxObj* m = mbx_of(mbx);
  Registry* r = registry_if_open();
  if (!m || !r) return -EFAULT;
  r->h->registry_lock.lock();
  int left = 0;
  if (m->state.load(std::memory_order_relaxed) == 1) {
    if (m->named_refs > 1) left = --m->named_refs;
    else mbx_kill(*r, *m);
  }
  r->h->registry_lock.unlock();
  return left;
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

int rt_mbx_evdrp(MBX* mbx, void* msg, int msg_size) {
  MbxObj* m = mbx_of(mbx);
  Registry* r = registry_if_open();
  if (!m || !r || msg_size < 0 || (!msg && msg_size > 0)) return RTE_OBJINV;
  m->lock.lock();
  const std::uint32_t k = m->state.load(std::memory_order_relaxed) == 1
                              ? peek(*r, *m, static_cast<char*>(msg), static_cast<std::uint32_t>(msg_size))
                              : 0;
  m->lock.unlock();
  return msg_size - static_cast<int>(k);
}

int rt_mbx_ovrwr_send(MBX* mbx, void* msg, int msg_size) {
  MbxObj* mp = mbx_of(mbx);
  Registry* r = registry_if_open();
  if (!mp || !r || msg_size < 0 || (!msg && msg_size > 0)) return RTE_OBJINV;
  MbxObj& m = *mp;
  const int tr = sem_wait(m.sndsem, std::nullopt, true);
  if (tr <= 0 || tr >= RTE_LOWERR) return msg_size;  // another sender holds the turn
  auto* p = static_cast<const char*>(msg);
  auto n = static_cast<std::uint32_t>(msg_size);
  m.lock.lock();
  if (m.state.load(std::memory_order_relaxed) == 1) {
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
    put(*r, m, p, n);
    wake_waiter(*r, m.data_waiter, Wake::ok);
  }
  m.lock.unlock();
  sem_signal(m.sndsem);
  return 0;
}

}  // extern "C"
