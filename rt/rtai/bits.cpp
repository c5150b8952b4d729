// RTAI event flags (rtai_bits.h) over the registry: a BITS object is an entry of the semaphore
// table flagged is_bits, its mask in bits_mask; waiters queue FIFO with their test in their slot.
// Semantics follow RTAI's base/ipc/bits (see the header for the compound-mask convention).
#include <optional>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_bits.h"

namespace reflex::rtai {
namespace {

bool test(std::uint64_t mask, int fun, std::uint64_t m) noexcept {
  const std::uint64_t m0 = m & 0xFFFFFFFFu, m1 = m >> 32;  // the two masks of the compound tests
  const auto all_set = [&](std::uint64_t x) { return (mask & x) == x; };
  const auto any_set = [&](std::uint64_t x) { return (mask & x) != 0; };
  const auto all_clr = [&](std::uint64_t x) { return (~mask & x) == x; };
  const auto any_clr = [&](std::uint64_t x) { return (~mask & x) != 0; };
  switch (fun) {
    case ALL_SET: return all_set(m);
    case ANY_SET: return any_set(m);
    case ALL_CLR: return all_clr(m);
    case ANY_CLR: return any_clr(m);
    case ALL_SET_AND_ANY_SET: return all_set(m0) && any_set(m1);
    case ALL_SET_AND_ALL_CLR: return all_set(m0) && all_clr(m1);
    case ALL_SET_AND_ANY_CLR: return all_set(m0) && any_clr(m1);
    case ANY_SET_AND_ALL_CLR: return any_set(m0) && all_clr(m1);
    case ANY_SET_AND_ANY_CLR: return any_set(m0) && any_clr(m1);
    case ALL_CLR_AND_ANY_CLR: return all_clr(m0) && any_clr(m1);
    case ALL_SET_OR_ANY_SET: return all_set(m0) || any_set(m1);
    case ALL_SET_OR_ALL_CLR: return all_set(m0) || all_clr(m1);
    case ALL_SET_OR_ANY_CLR: return all_set(m0) || any_clr(m1);
    case ANY_SET_OR_ALL_CLR: return any_set(m0) || all_clr(m1);
    case ANY_SET_OR_ANY_CLR: return any_set(m0) || any_clr(m1);
    case ALL_CLR_OR_ANY_CLR: return all_clr(m0) || any_clr(m1);
    default: return false;
  }
}

void apply(SemObj& b, int fun, std::uint64_t m) noexcept {
  switch (fun) {
    case SET_BITS: b.bits_mask |= m; break;
    case CLR_BITS: b.bits_mask &= ~m; break;
    case SET_CLR_BITS: b.bits_mask = (b.bits_mask | (m & 0xFFFFFFFFu)) & ~(m >> 32); break;
    default: break;
  }
}

SemObj* bits_of(const void* h) noexcept {
  SemObj* s = sem_of(h);
  return s && s->is_bits ? s : nullptr;
}

// Release the waiters (lock held): all of them (reset) or those whose test holds now (signal).
void release(Registry& r, SemObj& b, bool all) noexcept {
  std::uint32_t* link = &b.head;
  while (*link != kNone) {
    TaskSlot& t = r.tasks[*link];
    if (all || test(b.bits_mask, t.bits_testfun, t.bits_testmasks) || task_dead(t)) {
      *link = t.next;
      t.next = kNone;
      if (!task_dead(t)) grant(t, Wake::ok);
      else t.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
    } else {
      link = &t.next;
    }
  }
}

int bits_wait(BITS* h, int testfun, unsigned long testmasks, int exitfun, unsigned long exitmasks,
              std::optional<TimePoint> deadline, bool only_if, unsigned long* resulting) noexcept {
  SemObj* bp = bits_of(h);
  TaskSlot* me = self_or_implicit();
  Registry* rp = registry_if_open();
  if (!bp || !me || !rp) return RTE_OBJINV;
  SemObj& b = *bp;
  b.lock.lock();
  int rc = 0;
  unsigned long mask = b.bits_mask;
  if (test(b.bits_mask, testfun, testmasks)) {
    apply(b, exitfun, exitmasks);
    rc = only_if ? 1 : 0;
  } else if (only_if) {
    rc = 0;
  } else if (deadline && monotonic_now() >= *deadline) {
    rc = RTE_TIMOUT;
  } else {
    me->bits_testfun = testfun;
    me->bits_testmasks = testmasks;
    prepare_park(*me, WaitKind::bits, b.ref);
    enqueue(*rp, b.head, *me, true);
    const Wake w = park(b.lock, *me, deadline, true);
    if (w == Wake::ok) {
      mask = b.bits_mask;
      apply(b, exitfun, exitmasks);
    } else {
      if (w != Wake::removed) dequeue(*rp, b.head, *me);
      me->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
      rc = w == Wake::timeout ? RTE_TIMOUT : w == Wake::removed ? RTE_OBJREM : RTE_UNBLKD;
      mask = 0;
    }
  }
  b.lock.unlock();
  if (resulting) *resulting = mask;
  return rc;
}

BITS* bits_create(unsigned long name, unsigned long mask, bool named) noexcept {
  Registry* r = registry();
  if (!r) return nullptr;
  if (name != 0) free_dead_holder(*r, name);
  SemObj* found = nullptr;
  r->h->registry_lock.lock();
  if (name == 0) name = MAX_NAM2NUM + r->h->anon_names.fetch_add(1);
  for (std::uint32_t i = 0; named && i < r->lim.sems && !found; ++i) {
    SemObj& s = r->sems[i];
    if (s.state.load(std::memory_order_relaxed) == 1 && s.name == name && s.is_bits) found = &s;
  }
  if (!found && !name_in_use(*r, name)) {
    for (std::uint32_t i = 0; i < r->lim.sems; ++i) {
      SemObj& s = r->sems[i];
      if (s.state.load(std::memory_order_relaxed) != 0) continue;
      s.lock.lock();
      sem_reset(s, 0, CNT_SEM);
      s.name = name;
      s.creator = this_creator();
      s.turn = 0;
      s.named_refs = named ? 1 : 0;
      s.is_bits = 1;
      s.bits_mask = mask;
      s.state.store(1, std::memory_order_release);
      s.lock.unlock();
      found = &s;
      break;
    }
  }
  r->h->registry_lock.unlock();
  return reinterpret_cast<BITS*>(found);
}

}  // namespace
}  // namespace reflex::rtai

using namespace reflex::rtai;

extern "C" {

BITS* rt_bits_init(unsigned long name, unsigned long mask) { return bits_create(name, mask, false); }
BITS* rt_named_bits_init(const char* name, unsigned long mask) { return name ? bits_create(nam2num(name), mask, true) : nullptr; }

int rt_bits_delete(BITS* bits) {
  SemObj* b = bits_of(bits);
  Registry* r = registry_if_open();
  if (!b || !r) return RTE_OBJINV;
  r->h->registry_lock.lock();
  sem_kill(*r, *b);
  r->h->registry_lock.unlock();
  return 0;
}

int rt_named_bits_delete(BITS* bits) { return rt_bits_delete(bits); }

unsigned long rt_get_bits(BITS* bits) {
  SemObj* b = bits_of(bits);
  return b ? static_cast<unsigned long>(b->bits_mask) : static_cast<unsigned long>(RTE_OBJINV);
}

unsigned long rt_bits_reset(BITS* bits, unsigned long mask) {
  SemObj* b = bits_of(bits);
  Registry* r = registry_if_open();
  if (!b || !r) return static_cast<unsigned long>(RTE_OBJINV);
  b->lock.lock();
  const unsigned long old = b->bits_mask;
  b->bits_mask = mask;
  release(*r, *b, true);
  b->lock.unlock();
  return old;
}

unsigned long rt_bits_signal(BITS* bits, int setfun, unsigned long masks) {
  SemObj* b = bits_of(bits);
  Registry* r = registry_if_open();
  if (!b || !r) return static_cast<unsigned long>(RTE_OBJINV);
  b->lock.lock();
  apply(*b, setfun, masks);
  const unsigned long now = b->bits_mask;
  release(*r, *b, false);
  b->lock.unlock();
  return now;
}

int rt_bits_wait(BITS* b, int tf, unsigned long tm, int ef, unsigned long em, unsigned long* res) {
  return bits_wait(b, tf, tm, ef, em, std::nullopt, false, res);
}
int rt_bits_wait_if(BITS* b, int tf, unsigned long tm, int ef, unsigned long em, unsigned long* res) {
  return bits_wait(b, tf, tm, ef, em, std::nullopt, true, res);
}
int rt_bits_wait_until(BITS* b, int tf, unsigned long tm, int ef, unsigned long em, RTIME time, unsigned long* res) {
  return bits_wait(b, tf, tm, ef, em, deadline_at(time), false, res);
}
int rt_bits_wait_timed(BITS* b, int tf, unsigned long tm, int ef, unsigned long em, RTIME delay, unsigned long* res) {
  return bits_wait(b, tf, tm, ef, em, deadline_after(delay), false, res);
}

}  // extern "C"
