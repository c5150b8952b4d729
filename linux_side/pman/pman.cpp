// The CAMBADA PMAN C API (include/pman.h) over a process table in POSIX shared memory
// (pman_layout.hpp). The release decision is reflex's one rule, dispatch::is_released (through
// dispatch::activate, which also applies a pending timing change at the activation); precedences
// and timing changes are rt/dispatch's precedence.hpp / timing_change.hpp — the same code the
// vision dispatcher uses. This file is C++ only because those are. Every table operation holds the
// table's robust process-shared mutex, as CAMBADA's held its semaphore.
#include <errno.h>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <sched.h>
#include <signal.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <optional>
#include <string>

#include "linux_side/pman/include/pman.h"
#include "linux_side/pman/host.hpp"
#include "linux_side/pman/pman_internal.hpp"
#include "linux_side/pman/pman_layout.hpp"
#include "rt/dispatch/precedence.hpp"
#include "rt/dispatch/release_rule.hpp"
#include "rt/dispatch/timing_change.hpp"
#include "shared/layout.hpp"
#include "shared/shm_region.hpp"

// CAMBADA's globals: the current table and its ids (pman.h). pman_shmem_id / pman_sem_id are
// indices into this process's table list (below), not System V ids.
int pman_sem_id = -1;
int pman_shmem_id = -1;
PROC_TABLE_TYPE* p_table = nullptr;
int pamn_sem_id_LUT[MAX_MASTER_INSTANCE];
int pamn_shmem_id_LUT[MAX_MASTER_INSTANCE];
PROC_TABLE_TYPE* pman_p_table_LUT[MAX_MASTER_INSTANCE];

namespace reflex::pman::detail {

namespace P = reflex::pman;
namespace D = reflex::dispatch;

using QosFn = int (*)(int);

// The tables this process has mapped (the master's QoS function is valid in this process only).
struct Local {
  std::optional<reflex::shm::Region> region;
  PROC_TABLE_TYPE* table = nullptr;
  QosFn qos = nullptr;
  bool master = false;
};
std::array<Local, MAX_MASTER_INSTANCE> g_local;

Local* local_of(PROC_TABLE_TYPE* t) noexcept {
  if (!t) return nullptr;
  for (auto& l : g_local)
    if (l.table == t) return &l;
  return nullptr;
}

std::string region_name(key_t key) { return table_region_name(key); }

std::int64_t mono_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Guard::Guard(PROC_TABLE_TYPE* t) noexcept : m_(&P::layout_of(t)->ext.lock) {
  if (::pthread_mutex_lock(m_) == EOWNERDEAD) ::pthread_mutex_consistent(m_);
}
Guard::~Guard() { ::pthread_mutex_unlock(m_); }

TableExt& ext(PROC_TABLE_TYPE* t) noexcept { return P::layout_of(t)->ext; }

bool valid_index(int i) noexcept { return i >= 0 && i < PROC_TABLE_SIZE; }

int find(PROC_TABLE_TYPE* t, const char* name) noexcept {
  if (!name || !*name) return -1;
  for (int i = 0; i < PROC_TABLE_SIZE; ++i)
    if (std::strncmp(t->proc[i].PROC_name, name, PNAME_LEN + 1) == 0) return i;
  return -1;
}

bool used(const PROC_TYPE& p) noexcept { return p.PROC_name[0] != 0; }


// A trace event, CAMBADA's ring: the oldest is dropped (and counted) when it is full.
void trace(PROC_TABLE_TYPE* t, int pindex, char type, const timeval& when) noexcept {
  int last = t->evt_lastindex;
  if (last < 0 || last >= PMAN_TRACE_SIZE) last = 0;
  int first = t->evt_firstindex;
  if (first < 0 || first >= PMAN_TRACE_SIZE) first = 0;
  t->evt_trace[last] = PROC_TRACE_DATA{pindex, type, when};
  last = (last + 1) % PMAN_TRACE_SIZE;
  if (last == first) {
    first = (first + 1) % PMAN_TRACE_SIZE;
    ++ext(t).trace_overwritten;
  }
  t->evt_lastindex = last;
  t->evt_firstindex = first;
}

timeval wall_now() noexcept {
  timeval tv{};
  ::gettimeofday(&tv, nullptr);
  return tv;
}

// Deadline miss of the running (or just finished) instance of `i`, counted once per instance.
void check_deadline(PROC_TABLE_TYPE* t, int i, std::int64_t now_ns) noexcept {
  auto& p = t->proc[i];
  auto& e = ext(t).proc[i];
  if (e.miss_counted || e.release_ns == 0 || p.PROC_deadline <= 0) return;
  if (now_ns - e.release_ns > static_cast<std::int64_t>(p.PROC_deadline) * 1000) {
    ++p.PROC_ndm;
    e.miss_counted = 1;
    trace(t, i, 'D', wall_now());
  }
}

// One more epilogue of i; wakes whoever waits on the count (reflex-vision's host of i).
void notify_epilogue(PROC_TABLE_TYPE* t, int i) noexcept {
  auto* w = &ext(t).proc[i].epilogues;
  std::atomic_ref<std::uint32_t>(*w).fetch_add(1, std::memory_order_release);
  ::syscall(SYS_futex, w, FUTEX_WAKE, INT32_MAX, nullptr, nullptr, 0);
}

D::Timing timing_of(const PROC_TYPE& p) noexcept {
  return D::Timing{static_cast<std::uint32_t>(p.PROC_period < 1 ? 1 : p.PROC_period),
                   static_cast<std::uint32_t>(p.PROC_phase < 0 ? 0 : p.PROC_phase),
                   static_cast<std::uint32_t>(p.PROC_deadline < 1 ? 1 : p.PROC_deadline)};
}

void set_timing(PROC_TYPE& p, const D::Timing& t) noexcept {
  p.PROC_period = static_cast<int>(t.period);
  p.PROC_phase = static_cast<int>(t.phase);
  p.PROC_deadline = static_cast<int>(t.deadline);
}

void call_qos(PROC_TABLE_TYPE* t, int i) noexcept {
  const Local* l = local_of(t);
  if (!l || !l->qos) return;  // only the master's process has the function
  l->qos(i);
  ++ext(t).proc[i].qos_updates;
  t->proc[i].PROC_qosupdflag = 0;
  ext(t).proc[i].qos_now = 0;
}

// Remove every precedence that names index `k` (its entry is being emptied).
void forget_precedences(PROC_TABLE_TYPE* t, int k) noexcept {
  auto& p = t->proc[k];
  for (auto& n : p.PROC_pred_name) n[0] = 0;
  for (auto& s : p.PROC_succ_index) s = PMAN_NOINDEX;
  p.PROC_pred_mask = p.PROC_pred_met = 0;
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    auto& q = t->proc[i];
    q.PROC_pred_mask &= ~static_cast<unsigned long>(D::precedence_bit(k));
    q.PROC_pred_met &= ~static_cast<unsigned long>(D::precedence_bit(k));
    for (auto& s : q.PROC_succ_index)
      if (s == k) s = PMAN_NOINDEX;
    for (auto& n : q.PROC_pred_name)
      if (std::strncmp(n, p.PROC_name, PNAME_LEN + 1) == 0) n[0] = 0;
  }
}

void init_table(PROC_TABLE_TYPE* t, key_t shm_key, key_t sem_key, void* qosfun, int qos_size) {
  auto* l = P::layout_of(t);
  std::memset(static_cast<void*>(l), 0, sizeof(P::Layout));
  t->QoSupd = reinterpret_cast<int (*)()>(qosfun);  // for CAMBADA code that reads it; never called through
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
    auto& p = t->proc[i];
    for (auto& s : p.PROC_succ_index) s = PMAN_NOINDEX;
    p.PROC_qosdata = P::qos_offset(i);
    p.PROC_status = PROC_S_EMPTY;
  }
  auto& e = l->ext;
  e.qos_size = static_cast<std::uint32_t>(qos_size);
  e.shm_key = static_cast<std::int32_t>(shm_key);
  e.sem_key = static_cast<std::int32_t>(sem_key);
  e.master_pid = static_cast<std::int32_t>(::getpid());
  pthread_mutexattr_t a;
  ::pthread_mutexattr_init(&a);
  ::pthread_mutexattr_setpshared(&a, PTHREAD_PROCESS_SHARED);
  ::pthread_mutexattr_setrobust(&a, PTHREAD_MUTEX_ROBUST);
  ::pthread_mutex_init(&e.lock, &a);
  ::pthread_mutexattr_destroy(&a);
  // Release: everything above is visible to whoever sees the magic (TSan understands this, not a fence).
  std::atomic_ref(e.magic).store(P::kMagic, std::memory_order_release);
}

// One due process (ACTIV or PEND): release it if its predecessors finished (SIGCONT, stamps, trace),
// else mark it waiting. False when its process no longer exists.
bool release_one(PROC_TABLE_TYPE* t, int i) noexcept {
  auto& p = t->proc[i];
  auto& e = ext(t);
  if (!D::precedences_met(p.PROC_pred_mask, p.PROC_pred_met)) {
    if (p.PROC_status == PROC_S_ACTIV) ++e.proc[i].precedence_waits;
    p.PROC_status = PROC_S_PEND;
    return true;
  }
  p.PROC_status = PROC_S_READY;  // first: nobody reading the table sees "waiting" with nothing met
  p.PROC_pred_met = static_cast<unsigned long>(D::after_release(p.PROC_pred_met));
  const bool alive = !(::kill(p.PROC_id, PMAN_ACTIVATE_SIG) != 0 && errno == ESRCH);
  p.PROC_last_start = wall_now();
  e.proc[i].release_ns = mono_ns();
  e.proc[i].miss_counted = 0;
  trace(t, i, 'R', p.PROC_last_start);
  ++p.PROC_nact;
  return alive;
}

int take_slot(reflex::shm::Region r, PROC_TABLE_TYPE* t, QosFn qos, bool master) {
  for (int i = 0; i < MAX_MASTER_INSTANCE; ++i)
    if (!g_local[static_cast<std::size_t>(i)].table) {
      auto& l = g_local[static_cast<std::size_t>(i)];
      l.region.emplace(std::move(r));
      l.table = t;
      l.qos = qos;
      l.master = master;
      pman_shmem_id = pman_sem_id = i;
      p_table = t;
      return 0;
    }
  std::fprintf(stderr, "PMAN_init: more than %d process tables in one process\n", MAX_MASTER_INSTANCE);
  return -1;
}

int init_new(key_t shm_key, key_t sem_key, void* qosfun, int qos_size) {
  const std::string name = region_name(shm_key);
  if (qos_size < 0 || static_cast<std::size_t>(qos_size) > P::kQosSlot) {
    std::fprintf(stderr, "PMAN_init: QoSdata_sz %d: reflex keeps at most %zu bytes of QoS data per process\n", qos_size, P::kQosSlot);
    return -4;
  }
  auto info = reflex::shm::Region::inspect(name);
  if (info.exists && !info.stale) {
    std::fprintf(stderr, "PMAN_init (PMAN_NEW): process table %s belongs to the running master pid %d\n", name.c_str(),
                 static_cast<int>(info.creator_pid));
    return -1;
  }
  if (info.exists) (void)reflex::shm::Region::unlink(name);  // a crashed master's table: start over
  reflex::shm::CreateOptions co;
  co.mode = 0666;  // CAMBADA's tables are 0666: slaves may run as other users
  auto r = reflex::shm::Region::create(name, P::kKind, P::kLayoutVersion, sizeof(P::Layout), co);
  if (!r) {
    std::fprintf(stderr, "PMAN_init (PMAN_NEW): %s\n", r.error().message.c_str());
    return -1;
  }
  auto* t = static_cast<PROC_TABLE_TYPE*>(r->payload());
  init_table(t, shm_key, sem_key, qosfun, qos_size);
  if (take_slot(std::move(*r), t, reinterpret_cast<QosFn>(qosfun), true) != 0) return -1;
  sched_param sp{};
  sp.sched_priority = ::sched_get_priority_max(SCHED_FIFO);
  if (::sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr, "PMAN_init (PMAN_NEW): sched_setscheduler(SCHED_FIFO, %d): %s — the table is usable, the master "
                 "runs unprioritised; run as root or grant CAP_SYS_NICE / LimitRTPRIO=\n", sp.sched_priority, std::strerror(errno));
    return -3;
  }
  return 0;
}

}  // namespace reflex::pman::detail

namespace {

using namespace reflex::pman::detail;

int init_attach(key_t shm_key) {
  const std::string name = region_name(shm_key);
  auto r = reflex::shm::Region::open(name, P::kKind, P::kLayoutVersion, sizeof(P::Layout));
  if (!r) {
    if (r.error().code != reflex::Errc::not_found) std::fprintf(stderr, "PMAN_init (PMAN_ATTACH): %s\n", r.error().message.c_str());
    return -1;
  }
  auto* t = static_cast<PROC_TABLE_TYPE*>(r->payload());
  if (std::atomic_ref(P::layout_of(t)->ext.magic).load(std::memory_order_acquire) != P::kMagic)
    return -1;  // the master is still initialising it
  return take_slot(std::move(*r), t, nullptr, false);
}

}  // namespace

extern "C" {

int PMAN_init(key_t shmem_pman_key, key_t sem_pman_key, void* QoSfun, int QoSdata_sz, int create_flags) {
  const char* agent = std::getenv("AGENT");
  char* end = nullptr;
  const long n = agent ? std::strtol(agent, &end, 10) : -1;
  if (!agent || !*agent || *end != '\0' || n < 0 || n > 1000) {
    std::fprintf(stderr, "PMAN_init: AGENT=%s is not an agent number (the keys are offset by 2 * AGENT); set AGENT or use "
                 "PMAN_init2 with explicit keys\n", agent ? agent : "(unset)");
    return -1;
  }
  return PMAN_init2(shmem_pman_key + static_cast<key_t>(2 * n), sem_pman_key + static_cast<key_t>(2 * n), QoSfun,
                    QoSdata_sz, create_flags);
}

int PMAN_init2(key_t shmem_pman_key, key_t sem_pman_key, void* QoSfun, int QoSdata_sz, int create_flags) {
  switch (create_flags) {
    case PMAN_NEW: return init_new(shmem_pman_key, sem_pman_key, QoSfun, QoSdata_sz);
    case PMAN_ATTACH: return init_attach(shmem_pman_key);
    default: return -1;
  }
}

int PMAN_close(int close_flags) {
  Local* l = local_of(p_table);
  if (!l) return -1;
  if (close_flags != PMAN_CLFREE && close_flags != PMAN_CLLEAVE) return -4;
  if (close_flags == PMAN_CLFREE) {
    {
      Guard g(p_table);
      for (const auto& p : p_table->proc)
        if (p.PROC_id != PMAN_NOPID && p.PROC_id != ::getpid()) ::kill(p.PROC_id, SIGINT);
    }
    (void)reflex::shm::Region::unlink(l->region->name());
  }
  *l = Local{};  // unmaps
  p_table = nullptr;
  pman_shmem_id = pman_sem_id = -1;
  return 0;
}

int PMAN_procadd(char* p_name, int p_id, int p_period, int p_phase, int p_deadline, void* p_QoSdata, int p_QoSdata_sz) {
  if (!local_of(p_table)) return -1;
  if (!p_name || !*p_name || std::strlen(p_name) > PNAME_LEN || p_period < 1 || p_phase < 0 || p_deadline < 1) return -6;
  Guard g(p_table);
  if (p_QoSdata_sz < 0 || static_cast<std::uint32_t>(p_QoSdata_sz) > ext(p_table).qos_size) return -5;
  if (find(p_table, p_name) >= 0) return -3;
  int slot = -1;
  for (int i = 0; i < PROC_TABLE_SIZE && slot < 0; ++i)
    if (!used(p_table->proc[i])) slot = i;
  if (slot < 0) return -2;
  auto& p = p_table->proc[slot];
  forget_precedences(p_table, slot);
  reflex::copy_name(p.PROC_name, std::string_view(p_name));
  p.PROC_id = static_cast<pid_t>(p_id);
  p.PROC_period = p_period;
  p.PROC_phase = p_phase;
  p.PROC_deadline = p_deadline;
  p.PROC_qosdata = P::qos_offset(slot);
  if (p_QoSdata && p_QoSdata_sz > 0) std::memcpy(P::layout_of(p_table)->qos[slot], p_QoSdata, static_cast<std::size_t>(p_QoSdata_sz));
  p.PROC_qosupdflag = 1;
  p.PROC_status = PROC_S_IDLE;
  p.PROC_nact = p.PROC_ndm = 0;
  p.PROC_last_start = p.PROC_last_finish = timeval{};
  ext(p_table).proc[slot] = P::ProcExt{};
  ++p_table->nprocs;
  return 0;
}

int PMAN_procdel(char* p_name) {
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  const int i = find(p_table, p_name);
  if (i < 0) return -2;
  auto& p = p_table->proc[i];
  if (p.PROC_id != PMAN_NOPID) ::kill(p.PROC_id, SIGINT);
  forget_precedences(p_table, i);
  p.PROC_name[0] = 0;
  p.PROC_id = PMAN_NOPID;
  p.PROC_status = PROC_S_EMPTY;
  --p_table->nprocs;
  return 0;
}

int PMAN_attach(char* p_name, pid_t p_id) {
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  const int i = find(p_table, p_name);
  if (i < 0) return -2;
  p_table->proc[i].PROC_id = p_id;
  p_table->proc[i].PROC_qosupdflag = 1;  // its QoS applies at its next activation
  return 0;
}

int PMAN_deattach(char* p_name) {
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  const int i = find(p_table, p_name);
  if (i < 0) return -2;
  p_table->proc[i].PROC_id = PMAN_NOPID;
  return 0;
}

int PMAN_prec_add(char* p_name_pred, char* p_name_succ) {
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  const int succ = find(p_table, p_name_succ);
  if (succ < 0) return -3;
  const int pred = find(p_table, p_name_pred);
  if (pred < 0) return -2;
  std::array<std::uint64_t, PROC_TABLE_SIZE> required{};
  for (int i = 0; i < PROC_TABLE_SIZE; ++i) required[static_cast<std::size_t>(i)] = p_table->proc[i].PROC_pred_mask;
  if (D::closes_cycle(required, pred, succ)) return -5;
  auto& s = p_table->proc[succ];
  auto& p = p_table->proc[pred];
  int free_pred = -1, free_succ = -1;
  for (int k = PMAN_MAX_PRED - 1; k >= 0; --k)
    if (s.PROC_pred_name[k][0] == 0) free_pred = k;
  for (int k = PMAN_MAX_SUCC - 1; k >= 0; --k)
    if (p.PROC_succ_index[k] == PMAN_NOINDEX) free_succ = k;
  if (free_pred < 0 || free_succ < 0) return -4;
  reflex::copy_name(s.PROC_pred_name[free_pred], std::string_view(p.PROC_name, ::strnlen(p.PROC_name, PNAME_LEN)));
  p.PROC_succ_index[free_succ] = succ;
  s.PROC_pred_met = 0;
  s.PROC_pred_mask |= static_cast<unsigned long>(D::precedence_bit(pred));
  return 0;
}

int PMAN_QoSupd(char* p_name, void* QoSdata, int QoSdata_sz, char when_flag) {
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  const int i = find(p_table, p_name);
  if (i < 0) return -2;
  if (when_flag != PMAN_UPD_IMEDIATE && when_flag != PMAN_UPD_ONNEXTACT) return -3;
  if (QoSdata_sz < 0 || static_cast<std::uint32_t>(QoSdata_sz) > ext(p_table).qos_size) return -5;
  if (QoSdata && QoSdata_sz > 0) std::memcpy(P::layout_of(p_table)->qos[i], QoSdata, static_cast<std::size_t>(QoSdata_sz));
  p_table->proc[i].PROC_qosupdflag = 1;
  if (when_flag == PMAN_UPD_IMEDIATE) {
    const Local* l = local_of(p_table);
    if (l->master && l->qos) call_qos(p_table, i);
    else ext(p_table).proc[i].qos_now = 1;  // the master applies it at its next tick
  }
  return 0;
}

int PMAN_msgupd(char* p_name, int p_period, int p_phase, int p_deadline, char which_flag) {
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  const int i = find(p_table, p_name);
  if (i < 0) return -2;
  const auto flags = static_cast<unsigned char>(which_flag);
  const bool next = (flags & PMAN_UPD_ONNEXTACT) != 0;
  if (next && (flags & PMAN_UPD_IMEDIATE)) return -3;
  D::TimingChange c;
  if (flags & PMAN_UPD_PERIOD) c.fields |= D::kTimingPeriod;
  if (flags & PMAN_UPD_PHASE) c.fields |= D::kTimingPhase;
  if (flags & PMAN_UPD_DEADLINE) c.fields |= D::kTimingDeadline;
  if (((flags & PMAN_UPD_PERIOD) && p_period < 1) || ((flags & PMAN_UPD_PHASE) && p_phase < 0) ||
      ((flags & PMAN_UPD_DEADLINE) && p_deadline < 1))
    return -3;
  c.value = D::Timing{static_cast<std::uint32_t>(p_period < 0 ? 0 : p_period), static_cast<std::uint32_t>(p_phase < 0 ? 0 : p_phase),
                      static_cast<std::uint32_t>(p_deadline < 0 ? 0 : p_deadline)};
  if (D::check(c) != D::TimingChangeError::none) return -3;
  if (next) {
    ext(p_table).proc[i].pending.hold(c);
    return 0;
  }
  D::Timing t = timing_of(p_table->proc[i]);
  D::apply(t, c);
  set_timing(p_table->proc[i], t);
  ++ext(p_table).proc[i].timing_changes;
  trace(p_table, i, 'U', wall_now());
  return 0;
}

int PMAN_epilogue(char* p_name) {
  if (!local_of(p_table)) return -1;
  bool successors = false;
  {
    Guard g(p_table);
    const int i = find(p_table, p_name);
    if (i < 0) return -2;
    auto& p = p_table->proc[i];
    // The running instance is done. A newer activation already due (ACTIV / PEND: the instance
    // overran its period) stays due — CAMBADA's sets IDLE here and loses it.
    if (p.PROC_status == PROC_S_READY) p.PROC_status = PROC_S_IDLE;
    p.PROC_last_finish = wall_now();
    const std::int64_t now = mono_ns();
    ext(p_table).proc[i].finish_ns = now;
    trace(p_table, i, 'E', p.PROC_last_finish);
    check_deadline(p_table, i, now);
    notify_epilogue(p_table, i);
    for (int s : p.PROC_succ_index)
      if (valid_index(s)) {
        auto& q = p_table->proc[s];
        q.PROC_pred_met = static_cast<unsigned long>(D::predecessor_finished(q.PROC_pred_met, i));
        successors = true;
      }
  }
  if (successors) PMAN_release();
  return 0;
}

int PMAN_query(PROC_TYPE* pdata, int reset_flag) {
  static int next = 0;
  if (reset_flag) next = 0;
  if (!pdata) return -2;
  if (!local_of(p_table)) return -1;
  Guard g(p_table);
  for (int i = next < 0 ? 0 : next; i < PROC_TABLE_SIZE; ++i)
    if (used(p_table->proc[i])) {
      *pdata = p_table->proc[i];
      next = i + 1;
      return 0;
    }
  next = PROC_TABLE_SIZE;
  return 1;
}

int PMAN_tick(void) {
  if (!local_of(p_table)) return -1;
  bool due = false;
  {
    Guard g(p_table);
    auto& e = ext(p_table);
    const std::uint64_t tick = e.ticks;
    const std::int64_t now = mono_ns();
    for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
      auto& p = p_table->proc[i];
      if (!used(p)) continue;
      if (p.PROC_status == PROC_S_READY) check_deadline(p_table, i, now);  // still running: late?
      if (e.proc[i].qos_now) call_qos(p_table, i);
      if (p.PROC_id == PMAN_NOPID) continue;  // only attached processes are activated
      D::Timing t = timing_of(p);
      const D::Activation a = D::activate(tick, t, e.proc[i].pending);
      if (!a.released) continue;
      if (a.applied_change) {
        set_timing(p, t);
        ++e.proc[i].timing_changes;
        trace(p_table, i, 'U', wall_now());
      }
      if (p.PROC_qosupdflag) call_qos(p_table, i);
      if (p.PROC_status == PROC_S_READY || p.PROC_status == PROC_S_ACTIV || p.PROC_status == PROC_S_PEND) ++e.proc[i].overruns;
      p.PROC_status = PROC_S_ACTIV;
      due = true;
    }
    e.ticks = tick + 1;
    p_table->ticks = static_cast<int>(e.ticks & 0x7fffffff);
  }
  if (due) PMAN_release();
  return 0;
}

int PMAN_release(void) {
  if (!local_of(p_table)) return -1;
  std::array<int, PROC_TABLE_SIZE> gone{};
  int n_gone = 0;
  {
    Guard g(p_table);
    for (int i = 0; i < PROC_TABLE_SIZE; ++i) {
      auto& p = p_table->proc[i];
      if (p.PROC_id == PMAN_NOPID || !used(p)) continue;
      if (p.PROC_status != PROC_S_ACTIV && p.PROC_status != PROC_S_PEND) continue;
      if (!release_one(p_table, i)) gone[static_cast<std::size_t>(n_gone++)] = i;
    }
    for (int k = 0; k < n_gone; ++k) {  // the process no longer exists: detach it
      auto& p = p_table->proc[gone[static_cast<std::size_t>(k)]];
      p.PROC_id = PMAN_NOPID;
      p.PROC_status = PROC_S_IDLE;
    }
  }
  return 0;
}

int linux_sched_fifo(int pindex) {
  if (!p_table || !valid_index(pindex)) return -1;
  const PROC_TYPE& p = p_table->proc[pindex];
  if (p.PROC_id == PMAN_NOPID || !used(p)) return -1;
  int prio = 0;
  std::memcpy(&prio, P::layout_of(p_table)->qos[pindex], sizeof prio);
  sched_param sp{};
  sp.sched_priority = prio;
  if (::sched_setscheduler(p.PROC_id, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr, "linux_sched_fifo: sched_setscheduler(pid %d \"%s\", SCHED_FIFO, %d): %s\n", static_cast<int>(p.PROC_id),
                 p.PROC_name, prio, std::strerror(errno));
    return -3;
  }
  return 0;
}

}  // extern "C"
