// RTAI intertask messages over the shm registry: rt_send/rt_receive/rt_rpc/rt_return of an unsigned
// long, and the extended rt_sendx/rt_rpcx/rt_receivex/rt_returnx of buffers. All message state is
// under Header::msg_lock; senders queue by priority at the receiver. Extended payloads are copied
// directly within a process and staged through the sender's slot area (Limits::msg_bytes) between
// processes. Errors follow RTAI's NEWERR scheme: RTE_* codes cast to RT_TASK *, NULL for an _if
// that found no partner (base/ipc/msg).
#include <cstring>
#include <optional>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_msg.h"

namespace reflex::rtai {

namespace {

enum XKind : std::uint32_t { kPlain = 0, kRpcx = 1, kSendx = 2 };

struct XSend {
  XKind kind = kPlain;
  const void* sbuf = nullptr;
  int ssize = 0;
  void* rbuf = nullptr;
  int rsize = 0;
};

struct XRecv {
  bool extended = false;
  void* buf = nullptr;
  int size = 0;
  long* len = nullptr;
};

RT_TASK* err(int code) noexcept { return reinterpret_cast<RT_TASK*>(static_cast<long>(code)); }
RT_TASK* handle(TaskSlot* t) noexcept { return reinterpret_cast<RT_TASK*>(t); }

RT_TASK* code_of(Wake w) noexcept {
  return err(w == Wake::timeout ? RTE_TIMOUT : w == Wake::unblocked ? RTE_UNBLKD : RTE_OBJREM);
}

// The sender's payload as a receiver in `reader_pid` sees it.
const void* payload_of(Registry& r, const TaskSlot& s, int& bytes) noexcept {
  if (s.pid == my_pid()) {
    bytes = s.x_ssize;
    return reinterpret_cast<const void*>(s.x_sbuf);
  }
  bytes = s.x_staged;
  return r.stage(s);
}

// Hand a queued or handed-over message of `s` to the receiver (msg_lock held).
void deliver(Registry& r, TaskSlot& s, void* msg, const XRecv& x) noexcept {
  if (!x.extended) {
    if (msg) std::memcpy(msg, &s.send_msg, sizeof(unsigned long));  // RTAI writes an unsigned long
    return;
  }
  int bytes = 0;
  const void* src = s.x_kind != kPlain ? payload_of(r, s, bytes) : nullptr;
  const int n = bytes < x.size ? bytes : x.size;
  if (x.buf && n > 0) std::memcpy(x.buf, src, static_cast<std::size_t>(n));
  if (x.len) *x.len = n > 0 ? n : 0;
}

// After delivery: plain sends are done, sendx is returned at once, rpc/rpcx wait for rt_return.
void release_sender(TaskSlot& s) noexcept {
  if (s.send_rpc && s.x_kind != kSendx) {
    s.msg_state = 2;
    return;
  }
  s.msg_state = 0;
  grant(s, Wake::ok);
}

TaskSlot* find_sender(Registry& r, TaskSlot& me, TaskSlot* src) noexcept {
  for (std::uint32_t i = me.senders_head; i != kNone; i = r.tasks[i].next) {
    TaskSlot& s = r.tasks[i];
    if (!src || &s == src) return &s;
  }
  return nullptr;
}

// RTAI's priority inheritance through messages: a receiver runs at least at the priority of the
// tasks queued to send to it and of the rpc callers waiting for its rt_return (msg_lock held).
void msg_reprio(Registry& r, TaskSlot& rcv) noexcept {
  int best = rcv.base_prio;
  for (std::uint32_t i = rcv.senders_head; i != kNone; i = r.tasks[i].next) best = r.tasks[i].prio < best ? r.tasks[i].prio : best;
  for (std::uint32_t i = 0; i < r.lim.tasks; ++i) {
    const TaskSlot& s = r.tasks[i];
    if (s.state.load(std::memory_order_relaxed) == 1 && s.msg_state == 2 && s.send_to == rcv.index && s.prio < best)
      best = s.prio;
  }
  if (best != rcv.prio) apply_prio(rcv, best);
}

RT_TASK* msg_send(RT_TASK* to, unsigned long msg, std::optional<TimePoint> deadline, bool only_if, bool rpc,
                  void* reply, const XSend& x) noexcept {
  TaskSlot* dst = task_of(to);
  TaskSlot* me = self_or_implicit();
  Registry* rp = registry_if_open();
  if (!dst || !me || !rp || dst == me) return err(RTE_OBJINV);
  Registry& r = *rp;
  if (task_dead(*dst)) return err(RTE_OBJREM);
  // Stage an extended request for a receiver in another process (my own slot area: only I write it).
  me->x_kind = x.kind;
  me->x_sbuf = reinterpret_cast<std::uint64_t>(x.sbuf);
  me->x_ssize = x.ssize;
  me->x_rbuf = reinterpret_cast<std::uint64_t>(x.rbuf);
  me->x_rsize = x.rsize;
  me->x_reply_len = -1;
  me->x_staged = 0;
  if (x.kind != kPlain && dst->pid != me->pid && x.ssize > 0) {
    me->x_staged = x.ssize < static_cast<int>(r.lim.msg_bytes) ? x.ssize : static_cast<int>(r.lim.msg_bytes);
    if (x.ssize > me->x_staged)
      warn_once("msg-stage", "rt_sendx/rt_rpcx: a message to another process is longer than REFLEX_RTAI_MSG_BYTES "
                             "(default 1024) and is truncated to it; raise it when the namespace is created");
    std::memcpy(r.stage(*me), x.sbuf, static_cast<std::size_t>(me->x_staged));
  }
  const bool waits = rpc || x.kind == kSendx;  // sendx blocks until the receiver copied the buffer
  ShmMutex& lock = r.h->msg_lock;
  lock.lock();
  me->send_msg = msg;
  me->send_rpc = waits ? 1 : 0;
  me->send_to = dst->index;
  if (dst->recv_waiting && (dst->recv_filter == kNone || dst->recv_filter == me->index)) {
    dst->recv_waiting = 0;
    dst->recv_msg = msg;
    dst->recv_from = me->index;
    me->msg_state = waits ? 2 : 0;
    grant(*dst, Wake::ok);
    if (!waits) {
      lock.unlock();
      return handle(dst);
    }
  } else if (only_if || (deadline && monotonic_now() >= *deadline)) {
    lock.unlock();
    return only_if ? nullptr : err(RTE_TIMOUT);
  } else {
    me->msg_state = 1;
    enqueue(r, dst->senders_head, *me, false);
  }
  prepare_park(*me, me->msg_state == 1 ? WaitKind::msg_send : WaitKind::msg_return, dst->index);
  msg_reprio(r, *dst);
  const Wake w = park(lock, *me, deadline, true);
  RT_TASK* rc = handle(dst);
  if (w != Wake::ok) {
    if (me->msg_state == 1) dequeue(r, dst->senders_head, *me);
    me->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
    rc = code_of(w);
  } else if (rpc && reply) {
    std::memcpy(reply, &me->reply, sizeof(unsigned long));
  }
  me->msg_state = 0;
  if (w != Wake::ok && dst->state.load(std::memory_order_acquire) == 1) msg_reprio(r, *dst);
  if (w == Wake::ok && x.kind == kRpcx && me->x_reply_len >= 0 && x.rbuf) {  // a reply staged by another process
    const int n = me->x_reply_len < x.rsize ? me->x_reply_len : x.rsize;
    std::memcpy(x.rbuf, r.stage(*me), static_cast<std::size_t>(n));
  }
  lock.unlock();
  return rc;
}

RT_TASK* msg_receive(RT_TASK* from, void* msg, std::optional<TimePoint> deadline, bool only_if, bool peek,
                     const XRecv& x) noexcept {
  TaskSlot* me = self_or_implicit();
  Registry* rp = registry_if_open();
  if (!me || !rp) return err(RTE_OBJINV);
  Registry& r = *rp;
  TaskSlot* src = nullptr;
  if (from && !(src = task_of(from))) return err(RTE_OBJINV);
  ShmMutex& lock = r.h->msg_lock;
  lock.lock();
  if (TaskSlot* s = find_sender(r, *me, src)) {
    deliver(r, *s, msg, x);
    if (!peek) {
      dequeue(r, me->senders_head, *s);
      release_sender(*s);
      msg_reprio(r, *me);
    }
    lock.unlock();
    return handle(s);
  }
  if (only_if || peek) {
    lock.unlock();
    return nullptr;
  }
  if ((deadline && monotonic_now() >= *deadline) || (src && task_dead(*src))) {
    lock.unlock();
    return err(src && task_dead(*src) ? RTE_OBJREM : RTE_TIMOUT);
  }
  me->recv_waiting = 1;
  me->recv_filter = src ? src->index : kNone;
  prepare_park(*me, WaitKind::msg_receive, me->recv_filter);
  const Wake w = park(lock, *me, deadline, true);
  RT_TASK* rc;
  if (w == Wake::ok) {
    TaskSlot& s = r.tasks[me->recv_from];
    if (x.extended) deliver(r, s, msg, x);  // the sender waits for us: its buffer is still there
    else if (msg) std::memcpy(msg, &me->recv_msg, sizeof(unsigned long));  // a plain sender may be gone on
    if (s.msg_state == 2 && s.x_kind == kSendx) release_sender(s);  // its buffer is copied: done
    msg_reprio(r, *me);
    rc = handle(&s);
  } else {
    me->wait_kind = static_cast<std::uint32_t>(WaitKind::none);
    rc = code_of(w);
  }
  me->recv_waiting = 0;
  lock.unlock();
  return rc;
}

RT_TASK* msg_return(RT_TASK* task, unsigned long result, const void* buf, int size, bool extended) noexcept {
  TaskSlot* t = task_of(task);
  TaskSlot* me = self();
  Registry* rp = registry_if_open();
  if (!t || !rp) return err(RTE_OBJINV);
  if (!me) return nullptr;
  Registry& r = *rp;
  r.h->msg_lock.lock();
  TaskSlot* done = nullptr;
  if (t->msg_state == 2 && t->send_to == me->index && t->x_kind != kSendx) {
    t->reply = result;
    if (extended && t->x_kind == kRpcx && buf && size > 0) {
      int n = size < t->x_rsize ? size : t->x_rsize;
      if (t->pid == me->pid) {
        std::memcpy(reinterpret_cast<void*>(t->x_rbuf), buf, static_cast<std::size_t>(n));
      } else {
        if (n > static_cast<int>(r.lim.msg_bytes)) n = static_cast<int>(r.lim.msg_bytes);
        std::memcpy(r.stage(*t), buf, static_cast<std::size_t>(n));
        t->x_reply_len = n;
      }
    }
    t->msg_state = 0;
    grant(*t, Wake::ok);
    done = t;
    msg_reprio(r, *me);
  }
  r.h->msg_lock.unlock();
  return handle(done);
}

std::optional<TimePoint> until(RTIME time) noexcept { return deadline_at(time); }
std::optional<TimePoint> after(RTIME delay) noexcept { return deadline_after(delay); }

const XSend kPlainSend{};
const XRecv kPlainRecv{};

XSend rpcx(void* smsg, void* rmsg, int ssize, int rsize) noexcept {
  return XSend{kRpcx, smsg, ssize < 0 ? 0 : ssize, rmsg, rsize < 0 ? 0 : rsize};
}
XSend sendx(void* msg, int size) noexcept { return XSend{kSendx, msg, size < 0 ? 0 : size, nullptr, 0}; }
XRecv recvx(void* msg, int size, long* len) noexcept { return XRecv{true, msg, size < 0 ? 0 : size, len}; }

}  // namespace

void msg_forget_task(Registry& r, TaskSlot& t) noexcept {
  r.h->msg_lock.lock();
  while (TaskSlot* s = pop(r, t.senders_head)) {
    s->msg_state = 0;
    grant(*s, Wake::removed);
  }
  for (std::uint32_t i = 0; i < r.lim.tasks; ++i) {
    TaskSlot& s = r.tasks[i];
    if (&s == &t || s.state.load(std::memory_order_acquire) != 1) continue;
    if (s.msg_state == 2 && s.send_to == t.index) {
      s.msg_state = 0;
      grant(s, Wake::removed);
    } else if (s.recv_waiting && s.recv_filter == t.index) {
      s.recv_waiting = 0;
      grant(s, Wake::removed);
    }
  }
  if (t.msg_state == 1 && t.send_to < r.lim.tasks) dequeue(r, r.tasks[t.send_to].senders_head, t);
  t.msg_state = 0;
  t.recv_waiting = 0;
  r.h->msg_lock.unlock();
}

}  // namespace reflex::rtai

using namespace reflex::rtai;

extern "C" {

RT_TASK* rt_send(RT_TASK* t, unsigned long msg) { return msg_send(t, msg, std::nullopt, false, false, nullptr, kPlainSend); }
RT_TASK* rt_send_if(RT_TASK* t, unsigned long msg) { return msg_send(t, msg, std::nullopt, true, false, nullptr, kPlainSend); }
RT_TASK* rt_send_until(RT_TASK* t, unsigned long msg, RTIME time) {
  return msg_send(t, msg, until(time), false, false, nullptr, kPlainSend);
}
RT_TASK* rt_send_timed(RT_TASK* t, unsigned long msg, RTIME delay) {
  return msg_send(t, msg, after(delay), false, false, nullptr, kPlainSend);
}
RT_TASK* rt_rpc(RT_TASK* t, unsigned long to_do, void* result) {
  return msg_send(t, to_do, std::nullopt, false, true, result, kPlainSend);
}
RT_TASK* rt_rpc_if(RT_TASK* t, unsigned long to_do, void* result) {
  return msg_send(t, to_do, std::nullopt, true, true, result, kPlainSend);
}
RT_TASK* rt_rpc_until(RT_TASK* t, unsigned long to_do, void* result, RTIME time) {
  return msg_send(t, to_do, until(time), false, true, result, kPlainSend);
}
RT_TASK* rt_rpc_timed(RT_TASK* t, unsigned long to_do, void* result, RTIME delay) {
  return msg_send(t, to_do, after(delay), false, true, result, kPlainSend);
}

RT_TASK* rt_receive(RT_TASK* t, void* msg) { return msg_receive(t, msg, std::nullopt, false, false, kPlainRecv); }
RT_TASK* rt_receive_if(RT_TASK* t, void* msg) { return msg_receive(t, msg, std::nullopt, true, false, kPlainRecv); }
RT_TASK* rt_receive_until(RT_TASK* t, void* msg, RTIME time) {
  return msg_receive(t, msg, until(time), false, false, kPlainRecv);
}
RT_TASK* rt_receive_timed(RT_TASK* t, void* msg, RTIME delay) {
  return msg_receive(t, msg, after(delay), false, false, kPlainRecv);
}
RT_TASK* rt_evdrp(RT_TASK* t, void* msg) { return msg_receive(t, msg, std::nullopt, true, true, kPlainRecv); }

RT_TASK* rt_return(RT_TASK* t, unsigned long result) { return msg_return(t, result, nullptr, 0, false); }
RT_TASK* rt_returnx(RT_TASK* t, void* msg, int size) { return msg_return(t, 0, msg, size, true); }

int rt_isrpc(RT_TASK* task) {
  TaskSlot* t = task_of(task);
  TaskSlot* me = self();
  Registry* r = registry_if_open();
  if (!t || !me || !r) return 0;
  r->h->msg_lock.lock();
  const int rc = (t->msg_state == 2 && t->send_to == me->index && t->x_kind != kSendx) ? 1 : 0;
  r->h->msg_lock.unlock();
  return rc;
}

RT_TASK* rt_rpcx(RT_TASK* t, void* smsg, void* rmsg, int ssize, int rsize) {
  return t ? msg_send(t, 0, std::nullopt, false, true, nullptr, rpcx(smsg, rmsg, ssize, rsize)) : nullptr;
}
RT_TASK* rt_rpcx_if(RT_TASK* t, void* smsg, void* rmsg, int ssize, int rsize) {
  return t ? msg_send(t, 0, std::nullopt, true, true, nullptr, rpcx(smsg, rmsg, ssize, rsize)) : nullptr;
}
RT_TASK* rt_rpcx_until(RT_TASK* t, void* smsg, void* rmsg, int ssize, int rsize, RTIME time) {
  return t ? msg_send(t, 0, until(time), false, true, nullptr, rpcx(smsg, rmsg, ssize, rsize)) : nullptr;
}
RT_TASK* rt_rpcx_timed(RT_TASK* t, void* smsg, void* rmsg, int ssize, int rsize, RTIME delay) {
  return t ? msg_send(t, 0, after(delay), false, true, nullptr, rpcx(smsg, rmsg, ssize, rsize)) : nullptr;
}
RT_TASK* rt_sendx(RT_TASK* t, void* msg, int size) {
  return msg_send(t, 0, std::nullopt, false, false, nullptr, sendx(msg, size));
}
RT_TASK* rt_sendx_if(RT_TASK* t, void* msg, int size) {
  return msg_send(t, 0, std::nullopt, true, false, nullptr, sendx(msg, size));
}
RT_TASK* rt_sendx_until(RT_TASK* t, void* msg, int size, RTIME time) {
  return msg_send(t, 0, until(time), false, false, nullptr, sendx(msg, size));
}
RT_TASK* rt_sendx_timed(RT_TASK* t, void* msg, long size, RTIME delay) {
  return msg_send(t, 0, after(delay), false, false, nullptr, sendx(msg, static_cast<int>(size)));
}
RT_TASK* rt_receivex(RT_TASK* t, void* msg, int size, long* len) {
  return msg_receive(t, nullptr, std::nullopt, false, false, recvx(msg, size, len));
}
RT_TASK* rt_receivex_if(RT_TASK* t, void* msg, int size, long* len) {
  return msg_receive(t, nullptr, std::nullopt, true, false, recvx(msg, size, len));
}
RT_TASK* rt_receivex_until(RT_TASK* t, void* msg, int size, long* len, RTIME time) {
  return msg_receive(t, nullptr, until(time), false, false, recvx(msg, size, len));
}
RT_TASK* rt_receivex_timed(RT_TASK* t, void* msg, int size, long* len, RTIME delay) {
  return msg_receive(t, nullptr, after(delay), false, false, recvx(msg, size, len));
}
RT_TASK* rt_evdrpx(RT_TASK* t, void* msg, int size, long* len) {
  return msg_receive(t, nullptr, std::nullopt, true, true, recvx(msg, size, len));
}

}  // extern "C"
