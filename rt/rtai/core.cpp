// reflex::rtai core: the registry region, parking on futexes, queues, time conversions (see core.hpp).
#include "rt/rtai/core.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <set>
#include <string>
#include <thread>

#include "rt/rtai/include/rtai_lxrt.h"
#include "shared/shm_region.hpp"

namespace reflex::rtai {

void ShmMutex::init() noexcept {
  pthread_mutexattr_t a;
  pthread_mutexattr_init(&a);
  pthread_mutexattr_setpshared(&a, PTHREAD_PROCESS_SHARED);
  pthread_mutexattr_setrobust(&a, PTHREAD_MUTEX_ROBUST);
  pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  pthread_mutex_init(&m, &a);
  pthread_mutexattr_destroy(&a);
}

void ShmMutex::lock() noexcept {
  if (pthread_mutex_lock(&m) == EOWNERDEAD) pthread_mutex_consistent(&m);  // a holder died: state is ours
}

void ShmMutex::unlock() noexcept { pthread_mutex_unlock(&m); }

namespace {

std::string g_namespace;
std::once_flag g_once;
Layout* g_layout = nullptr;
shm::Region* g_region = nullptr;  // leaked on purpose: threads may still run during exit
std::atomic<pid_t> g_pid{0};  // getpid() is a syscall: cached, refreshed in a forked child
thread_local TaskSlot* t_self = nullptr;
thread_local pid_t t_self_pid = 0;
thread_local pid_t t_self_tid = 0;

std::string ns_name() {
  const char* e = std::getenv("REFLEX_RTAI_NAMESPACE");
  std::string n = (e && *e) ? e : "reflex-rtai";
  for (auto& c : n)
    if (c == '/') c = '_';
  return n;
}

void init_layout(Layout& l) {
  l.header.layout_version = kLayoutVersion;
  l.header.registry_lock.init();
  l.header.msg_lock.init();
  l.header.anon_names.store(1, std::memory_order_relaxed);
  for (std::uint32_t i = 0; i < kMaxTasks; ++i) {
    l.tasks[i].index = i;
    l.tasks[i].next = kNone;
    l.tasks[i].senders_head = kNone;
  }
  for (std::uint32_t i = 0; i < kMaxSems; ++i) {
    l.sems[i].index = i;
    l.sems[i].lock.init();
    l.sems[i].head = kNone;
  }
  for (std::uint32_t i = 0; i < kMaxMbx; ++i) {
    l.mbx[i].index = i;
    l.mbx[i].lock.init();
    l.mbx[i].sndsem.lock.init();
    l.mbx[i].rcvsem.lock.init();
    l.mbx[i].sndsem.head = l.mbx[i].rcvsem.head = kNone;
  }
  for (std::uint32_t i = 0; i < kMaxShm; ++i) l.shm[i].index = i;
  l.header.initialised.store(1, std::memory_order_release);  // pairs with the acquire in open_layout
}

void open_layout() {
  Clock::init();
  g_namespace = ns_name();
  g_pid.store(::getpid());
  pthread_atfork(nullptr, nullptr, [] {  // a forked child is no task yet
    t_self = nullptr;
    g_pid.store(::getpid());
  });
  shm::CreateOptions opts;
  opts.reclaim_stale = false;  // the registry outlives its creator, as RTAI's kernel objects do
  auto r = shm::Region::create(g_namespace, "reflex.rtai", kLayoutVersion, sizeof(Layout), opts);
  if (r) {
    g_region = new shm::Region(std::move(*r));
    init_layout(*new (g_region->payload()) Layout);
  } else if (r.error().code == Errc::already_exists || r.error().code == Errc::stale) {
    auto o = shm::Region::open(g_namespace, "reflex.rtai", kLayoutVersion, sizeof(Layout));
    if (!o) {
      std::fprintf(stderr, "reflex-rtai: %s\n", o.error().message.c_str());
      return;
    }
    g_region = new shm::Region(std::move(*o));
  } else {
    std::fprintf(stderr, "reflex-rtai: %s\n", r.error().message.c_str());
    return;
  }
  auto* l = static_cast<Layout*>(g_region->payload());
  for (int i = 0; i < 2000 && l->header.initialised.load(std::memory_order_acquire) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (l->header.initialised.load(std::memory_order_acquire) == 0) {
    std::fprintf(stderr, "reflex-rtai: registry /%s was never initialised (remove /dev/shm/%s)\n",
                 g_namespace.c_str(), g_namespace.c_str());
    return;
  }
  g_layout = l;
}

long futex(std::atomic<std::uint32_t>* w, int op, std::uint32_t val, const timespec* ts, std::uint32_t mask) {
  return ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(w), op, val, ts, nullptr, mask);
}

}  // namespace

Layout* layout() noexcept {
  try {
    std::call_once(g_once, open_layout);
  } catch (...) {
    return nullptr;
  }
  return g_layout;
}

TaskSlot* self() noexcept {
  // The slot must still be this thread's: deleted elsewhere and reused by another thread, it is not.
  if (t_self && t_self_pid == g_pid.load(std::memory_order_relaxed) && t_self->state.load(std::memory_order_acquire) == 1 &&
      t_self->tid == t_self_tid && t_self->pid == t_self_pid)
    return t_self;
  return nullptr;
}

// Set by the task code when a thread becomes a task (declared in tasks.cpp).
void set_self(TaskSlot* t) noexcept {
  t_self = t;
  t_self_pid = ::getpid();
  t_self_tid = static_cast<pid_t>(::syscall(SYS_gettid));
}

void enqueue(Layout& l, std::uint32_t& head, TaskSlot& t, bool fifo) noexcept {
  std::uint32_t* link = &head;
  while (*link != kNone) {
    TaskSlot& q = l.tasks[*link];
    if (!fifo && q.prio > t.prio) break;  // RTAI: lower number first; FIFO among equals
    link = &q.next;
  }
  t.next = *link;
  *link = t.index;
}

bool dequeue(Layout& l, std::uint32_t& head, TaskSlot& t) noexcept {
  for (std::uint32_t* link = &head; *link != kNone; link = &l.tasks[*link].next) {
    if (*link == t.index) {
      *link = t.next;
      t.next = kNone;
      return true;
    }
  }
  return false;
}

TaskSlot* pop(Layout& l, std::uint32_t& head) noexcept {
  if (head == kNone) return nullptr;
  TaskSlot& t = l.tasks[head];
  head = t.next;
  t.next = kNone;
  return &t;
}

void prepare_park(TaskSlot& me) noexcept {
  me.granted.store(0, std::memory_order_relaxed);
  me.wake_result = static_cast<std::int32_t>(Wake::ok);
}

Wake park(ShmMutex& lock, TaskSlot& me, std::optional<TimePoint> deadline) noexcept {
  // Read the futex word before unlocking: a grant after the unlock changes it, so the wait below
  // returns at once instead of sleeping through the wake-up.
  std::uint32_t seq = me.wake_seq.load(std::memory_order_acquire);
  lock.unlock();
  timespec ts{};
  if (deadline) {
    const auto ns = deadline->time_since_epoch().count();
    ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  }
  // FUTEX_WAIT_BITSET takes an absolute CLOCK_MONOTONIC deadline (Clock's epoch); not PRIVATE:
  // the word is in shared memory and the waker may be another process.
  while (me.granted.load(std::memory_order_acquire) == 0) {
    const long rc = futex(&me.wake_seq, FUTEX_WAIT_BITSET, seq, deadline ? &ts : nullptr, FUTEX_BITSET_MATCH_ANY);
    if (rc != 0 && errno == ETIMEDOUT) break;
    seq = me.wake_seq.load(std::memory_order_acquire);
  }
  lock.lock();
  if (me.granted.load(std::memory_order_acquire) == 0) return Wake::timeout;  // caller unqueues itself
  return static_cast<Wake>(me.wake_result);
}

void grant(TaskSlot& t, Wake result) noexcept {
  t.wake_result = static_cast<std::int32_t>(result);
  t.granted.store(1, std::memory_order_release);
  t.wake_seq.fetch_add(1, std::memory_order_release);
  futex(&t.wake_seq, FUTEX_WAKE, 1, nullptr, 0);
}

TimePoint counts_to_time(long long counts) noexcept {
  return Tsc::to_time(Tsc::Ticks{static_cast<std::uint64_t>(counts)});
}

long long time_to_counts(TimePoint t) noexcept {
  const auto& c = Clock::calibration();
  if (c.source != ClockSource::tsc) return t.time_since_epoch().count();
  const std::int64_t dns = t.time_since_epoch().count() - c.mono_anchor_ns;
  const __int128 dt = (static_cast<__int128>(dns) << c.shift) / static_cast<__int128>(c.mult);
  return static_cast<long long>(static_cast<__int128>(c.tsc_anchor) + dt);
}

Duration counts_to_duration(long long counts) noexcept {
  if (counts < 0) return -Tsc::to_duration(static_cast<std::uint64_t>(-counts));
  return Tsc::to_duration(static_cast<std::uint64_t>(counts));
}

long long duration_to_counts(Duration d) noexcept {
  if (d.count() < 0) return -static_cast<long long>(Tsc::from_duration(-d));
  return static_cast<long long>(Tsc::from_duration(d));
}

bool strict_mode() noexcept {
  const char* e = std::getenv("REFLEX_RT_STRICT");
  return e && std::strcmp(e, "1") == 0;
}

void warn_once(const char* key, const char* message) noexcept {
  static std::mutex m;
  static std::set<std::string>* seen = new std::set<std::string>;
  try {
    std::lock_guard<std::mutex> g(m);
    if (!seen->insert(key).second) return;
  } catch (...) {
  }
  std::fprintf(stderr, "reflex-rtai: %s\n", message);
}

std::int64_t task_cpu_ns(const TaskSlot& t) noexcept {
  if (t.pid == ::getpid()) {
    // The per-thread CPU clock id of thread `tid` (what pthread_getcpuclockid computes); the kernel
    // only serves it for threads of the calling process.
    const clockid_t cid = static_cast<clockid_t>((~static_cast<unsigned>(t.tid) << 3) | 6u);
    timespec ts{};
    if (::clock_gettime(cid, &ts) == 0) return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  }
  // Other processes: /proc/<pid>/task/<tid>/schedstat, first field = ns on the CPU.
  char path[64];
  std::snprintf(path, sizeof path, "/proc/%d/task/%d/schedstat", t.pid, t.tid);
  std::FILE* f = std::fopen(path, "r");
  if (!f) return -1;
  long long ns = -1;
  if (std::fscanf(f, "%lld", &ns) != 1) ns = -1;
  std::fclose(f);
  return ns;
}

namespace {
template <class T, std::size_t N>
T* slot_of(T (&table)[N], const void* handle) noexcept {
  if (!handle) return nullptr;
  auto* p = static_cast<const std::byte*>(handle);
  auto* b = reinterpret_cast<const std::byte*>(&table[0]);
  if (p < b || p >= b + sizeof(table) || (p - b) % sizeof(T) != 0) return nullptr;
  return &table[static_cast<std::size_t>(p - b) / sizeof(T)];
}
}  // namespace

TaskSlot* task_of(const void* handle) noexcept {
  Layout* l = g_layout;
  if (!l) return nullptr;
  TaskSlot* t = slot_of(l->tasks, handle);
  return t && t->state.load(std::memory_order_acquire) == 1 ? t : nullptr;
}
SemObj* sem_of(const void* handle) noexcept {
  Layout* l = g_layout;
  return l ? slot_of(l->sems, handle) : nullptr;
}
MbxObj* mbx_of(const void* handle) noexcept {
  Layout* l = g_layout;
  return l ? slot_of(l->mbx, handle) : nullptr;
}

const std::string& namespace_name() noexcept { return g_namespace; }

}  // namespace reflex::rtai

extern "C" {

const char* reflex_rtai_namespace(void) {
  reflex::rtai::layout();
  return reflex::rtai::namespace_name().c_str();
}

int reflex_rtai_unlink(void) {
  using namespace reflex::rtai;
  Layout* l = layout();
  const std::string ns = namespace_name();
  if (l) {
    for (auto& s : l->shm) {
      if (s.state.load() == 1) {
        const std::string n = "/" + ns + ".shm." + std::to_string(s.name);
        ::shm_unlink(n.c_str());
      }
    }
  }
  return reflex::shm::Region::unlink(ns) ? 0 : -1;
}

unsigned long nam2num(const char* name) {
  unsigned long v = 0;
  int i = 0;
  for (; i < 6 && name[i]; ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    unsigned long d;
    if (c >= 'a' && c <= 'z') d = 10ul + (c - 'a');
    else if (c >= 'A' && c <= 'Z') d = 10ul + (c - 'A');
    else if (c >= '0' && c <= '9') d = c - '0';
    else if (c == '_') d = 36;
    else if (c == '@') d = 37;
    else if (c == '.') d = 38;
    else d = 39;
    v = v * 40 + d;
  }
  return i > 0 ? v + 2 : 0xFFFFFFFFul;
}

void num2nam(unsigned long num, char* name) {
  if (num >= MAX_NAM2NUM || num < 2) {
    std::memcpy(name, "|null|", 7);
    return;
  }
  static const char digits[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ_@.$";
  char tmp[6];
  int n = 0;
  num -= 2;
  while (num && n < 6) {
    tmp[n++] = digits[num % 40];
    num /= 40;
  }
  for (int k = 0; k < n; ++k) name[k] = tmp[n - 1 - k];
  name[n] = 0;
}

}  // extern "C"
