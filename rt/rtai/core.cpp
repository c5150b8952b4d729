// reflex::rtai core: the registry region, parking on futexes, queues, time conversions (see core.hpp).
#include "rt/rtai/core.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <linux/futex.h>
#include <signal.h>
#include <sched.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <new>
#include <set>
#include <string>
#include <thread>

#include "rt/rtai/include/rtai_lxrt.h"
#include "shared/shm_region.hpp"

namespace reflex::rtai {

void ShmMutex::init(bool priority_inherit) noexcept {
  pthread_mutexattr_t a;
  pthread_mutexattr_init(&a);
  pthread_mutexattr_setpshared(&a, PTHREAD_PROCESS_SHARED);
  pthread_mutexattr_setrobust(&a, PTHREAD_MUTEX_ROBUST);
  if (priority_inherit) pthread_mutexattr_setprotocol(&a, PTHREAD_PRIO_INHERIT);
  pthread_mutex_init(&m, &a);
  pthread_mutexattr_destroy(&a);
}

void ShmMutex::lock() noexcept {
  if (pthread_mutex_lock(&m) == EOWNERDEAD) pthread_mutex_consistent(&m);  // a holder died: state is ours
}

void ShmMutex::unlock() noexcept { pthread_mutex_unlock(&m); }

bool ShmMutex::owner_died() const noexcept {
  // glibc keeps the robust futex word in __data.__lock; the kernel sets FUTEX_OWNER_DIED in it when
  // the owning thread exits or is killed (Documentation/locking/robust-futex-ABI.rst).
  return (__atomic_load_n(&m.__data.__lock, __ATOMIC_ACQUIRE) & FUTEX_OWNER_DIED) != 0;
}

namespace {

std::string g_namespace;
std::once_flag g_once;
Registry g_reg;
Registry* g_reg_ptr = nullptr;
// The mapping lives in static storage and is never destroyed (threads may still run during exit);
// not on the heap, where a pointer only stored (and so optimised away) looks like a leak.
alignas(shm::Region) std::byte g_region_storage[sizeof(shm::Region)];
shm::Region* g_region = nullptr;
std::atomic<pid_t> g_pid{0};      // getpid() is a syscall: cached, refreshed in a forked child
std::atomic<std::uint64_t> g_starttime{0};  // this process's start time (tells a reused pid apart)
thread_local TaskSlot* t_self = nullptr;
thread_local pid_t t_self_pid = 0;
thread_local pid_t t_self_tid = 0;

constexpr Duration kReapInterval = std::chrono::milliseconds(200);

std::string ns_name() {
  const char* e = std::getenv("REFLEX_RTAI_NAMESPACE");
  std::string n = (e && *e) ? e : "reflex-rtai";
  for (auto& c : n)
    if (c == '/') c = '_';
  return n;
}

std::uint64_t env_u64(const char* name, std::uint64_t def, std::uint64_t lo, std::uint64_t hi) {
  const char* e = std::getenv(name);
  if (!e || !*e) return def;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(e, &end, 0);
  if (!end || *end || v < lo || v > hi) {
    std::fprintf(stderr, "reflex-rtai: %s=%s is not a number in %llu..%llu; using %llu\n", name, e,
                 static_cast<unsigned long long>(lo), static_cast<unsigned long long>(hi),
                 static_cast<unsigned long long>(def));
    return def;
  }
  return v;
}

std::uint64_t align64(std::uint64_t v) { return (v + 63) & ~std::uint64_t{63}; }

// Offsets of the tables after the header, for the given limits.
void plan(Header& h, const Limits& l) {
  std::uint64_t off = align64(sizeof(Header));
  h.off_tasks = off;
  off = align64(off + sizeof(TaskSlot) * l.tasks);
  h.off_sems = off;
  off = align64(off + sizeof(SemObj) * l.sems);
  h.off_mbx = off;
  off = align64(off + sizeof(MbxObj) * l.mbx);
  h.off_shm = off;
  off = align64(off + sizeof(ShmRec) * l.shm);
  h.off_arena = off;
  off = align64(off + l.arena_bytes);
  h.off_msg = off;
  off = align64(off + std::uint64_t{l.msg_bytes} * l.tasks);
  h.total_bytes = off;
}

void bind(Registry& r, std::byte* base) {
  r.h = reinterpret_cast<Header*>(base);
  r.lim = r.h->limits;
  r.tasks = reinterpret_cast<TaskSlot*>(base + r.h->off_tasks);
  r.sems = reinterpret_cast<SemObj*>(base + r.h->off_sems);
  r.mbx = reinterpret_cast<MbxObj*>(base + r.h->off_mbx);
  r.shm = reinterpret_cast<ShmRec*>(base + r.h->off_shm);
  r.arena = base + r.h->off_arena;
  r.msgbuf = base + r.h->off_msg;
}

void init_sem(SemObj& s, std::uint32_t ref) {
  s.ref = ref;
  s.lock.init(true);
  s.head = kNone;
  s.owner = kNone;
}

void init_layout(Registry& r) {
  Header& h = *r.h;
  h.layout_version = kLayoutVersion;
  h.registry_lock.init(true);
  h.msg_lock.init(true);
  h.anon_names.store(1, std::memory_order_relaxed);
  for (std::uint32_t i = 0; i < r.lim.tasks; ++i) {
    TaskSlot& t = *new (&r.tasks[i]) TaskSlot{};
    t.index = i;
    t.next = kNone;
    t.senders_head = kNone;
    t.life.init(false);
    t.self_lock.init(true);
  }
  for (std::uint32_t i = 0; i < r.lim.sems; ++i) init_sem(*new (&r.sems[i]) SemObj{}, i);
  for (std::uint32_t i = 0; i < r.lim.mbx; ++i) {
    MbxObj& m = *new (&r.mbx[i]) MbxObj{};
    m.index = i;
    m.lock.init(true);
    init_sem(m.sndsem, r.mbx_ref_base() + 2 * i);
    init_sem(m.rcvsem, r.mbx_ref_base() + 2 * i + 1);
  }
  for (std::uint32_t i = 0; i < r.lim.shm; ++i) {
    ShmRec& s = *new (&r.shm[i]) ShmRec{};
    s.index = i;
  }
  h.initialised.store(1, std::memory_order_release);  // pairs with the acquire in open_registry
}

bool create_registry() {
  const Limits l = limits_from_env();
  Header probe{};
  plan(probe, l);
  shm::CreateOptions opts;
  opts.reclaim_stale = false;  // the registry outlives its creator, as RTAI's kernel objects do
  auto r = shm::Region::create(g_namespace, "reflex.rtai", kLayoutVersion, probe.total_bytes, opts);
  if (!r) return false;
  g_region = new (g_region_storage) shm::Region(std::move(*r));
  auto* base = static_cast<std::byte*>(g_region->payload());
  Header* h = new (base) Header{};
  h->limits = l;
  plan(*h, l);
  bind(g_reg, base);
  init_layout(g_reg);
  return true;
}

// Opens the registry another process created; false with the reason if it cannot be used.
bool attach_registry(std::string& why) {
  const auto info = shm::Region::inspect(g_namespace);
  auto o = shm::Region::open(g_namespace, "reflex.rtai", kLayoutVersion, info.payload_size);
  if (!o) {
    why = o.error().message;
    return false;
  }
  auto* base = static_cast<std::byte*>(o->payload());
  auto* h = reinterpret_cast<Header*>(base);
  if (shm::wait_initialised(h->initialised, g_namespace) != shm::InitWait::ready ||
      h->total_bytes > info.payload_size) {
    why = "registry /" + g_namespace + " was never completely initialised (stop the programs using it, or remove /dev/shm/" +
          g_namespace + ")";
    return false;
  }
  g_region = new (g_region_storage) shm::Region(std::move(*o));
  bind(g_reg, base);
  return true;
}

// True if a process other than this one has /dev/shm/<name> mapped (read from /proc/<pid>/maps;
// processes whose maps cannot be read are not counted: they are other users', who cannot map it).
bool mapped_elsewhere(const std::string& name) {
  const std::string needle = "/dev/shm/" + name;
  DIR* d = ::opendir("/proc");
  if (!d) return true;
  bool found = false;
  const pid_t me = ::getpid();
  while (dirent* e = ::readdir(d)) {
    const long pid = std::strtol(e->d_name, nullptr, 10);
    if (pid <= 0 || pid == me) continue;
    std::FILE* f = std::fopen(("/proc/" + std::string(e->d_name) + "/maps").c_str(), "re");
    if (!f) continue;
    char line[512];
    while (!found && std::fgets(line, sizeof line, f)) {
      const char* at = std::strstr(line, needle.c_str());
      if (at && (at[needle.size()] == '\n' || at[needle.size()] == ' ' || at[needle.size()] == '\0')) found = true;
    }
    std::fclose(f);
    if (found) break;
  }
  ::closedir(d);
  return found;
}

void open_registry() {
  Clock::init();
  g_namespace = ns_name();
  g_pid.store(::getpid());
  g_starttime.store(shm::process_starttime(::getpid()));
  pthread_atfork(nullptr, nullptr, [] {  // a forked child is no task yet
    t_self = nullptr;
    g_pid.store(::getpid());
    g_starttime.store(0);  // read again (allocation-free) when the child first creates something
  });
  if (create_registry()) {
    g_reg_ptr = &g_reg;
    return;
  }
  std::string why;
  if (attach_registry(why)) {
    g_reg_ptr = &g_reg;
    return;
  }
  // A registry nobody can use (another reflex version's layout, or a creator that died while laying
  // it out) is replaced when its creator is gone and no process maps it any more (RTAI's objects do
  // not outlive a reboot either); otherwise it is reported.
  if (shm::Region::inspect(g_namespace).stale && !mapped_elsewhere(g_namespace)) {
    if (shm::Region::unlink(g_namespace) && create_registry()) {
      std::fprintf(stderr, "reflex-rtai: replaced the unused registry /%s (%s)\n", g_namespace.c_str(), why.c_str());
      g_reg_ptr = &g_reg;
      return;
    }
  }
  std::fprintf(stderr, "reflex-rtai: %s\n", why.c_str());
}

long futex(std::atomic<std::uint32_t>* w, int op, std::uint32_t val, const timespec* ts, std::uint32_t mask) {
  return ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(w), op, val, ts, nullptr, mask);
}

timespec to_timespec(TimePoint t) {
  const auto ns = t.time_since_epoch().count();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

}  // namespace

Limits limits_from_env() noexcept {
  Limits l;
  l.tasks = static_cast<std::uint32_t>(env_u64("REFLEX_RTAI_MAX_TASKS", l.tasks, 2, 65535));
  l.sems = static_cast<std::uint32_t>(env_u64("REFLEX_RTAI_MAX_SEMS", l.sems, 1, 1u << 20));
  l.mbx = static_cast<std::uint32_t>(env_u64("REFLEX_RTAI_MAX_MBX", l.mbx, 1, 1u << 16));
  l.shm = static_cast<std::uint32_t>(env_u64("REFLEX_RTAI_MAX_SHM", l.shm, 1, 1u << 16));
  l.arena_bytes = env_u64("REFLEX_RTAI_MBX_ARENA", l.arena_bytes, 4096, std::uint64_t{1} << 34);
  l.msg_bytes = static_cast<std::uint32_t>(align64(env_u64("REFLEX_RTAI_MSG_BYTES", l.msg_bytes, 64, 1u << 24)));
  return l;
}

SemObj* Registry::sem_by_ref(std::uint32_t ref) const noexcept {
  if (ref < lim.sems) return &sems[ref];
  const std::uint32_t m = ref - lim.sems;
  if (m / 2 >= lim.mbx) return nullptr;
  return (m & 1) ? &mbx[m / 2].rcvsem : &mbx[m / 2].sndsem;
}

Registry* registry() noexcept {
  try {
    std::call_once(g_once, open_registry);
  } catch (...) {
    return nullptr;
  }
  return g_reg_ptr;
}

Registry* registry_if_open() noexcept { return g_reg_ptr; }

namespace {

// State letter and start time of `pid` from /proc/<pid>/stat, read into a stack buffer: this runs in
// blocked real-time waiters (the reaper), which must not allocate. False if the process is gone.
bool proc_stat(std::int32_t pid, char& state, std::uint64_t& starttime) noexcept {
  char path[40];
  std::snprintf(path, sizeof path, "/proc/%d/stat", static_cast<int>(pid));
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  char buf[1024];
  std::size_t len = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf + len, sizeof buf - 1 - len);
    if (n > 0) len += static_cast<std::size_t>(n);
    if (n > 0 && len < sizeof buf - 1) continue;
    if (n < 0 && errno == EINTR) continue;
    break;
  }
  ::close(fd);
  buf[len] = '\0';
  const char* p = std::strrchr(buf, ')');  // comm may contain spaces and parentheses
  if (p == nullptr || p[1] != ' ') return false;
  p += 2;
  state = *p;
  // fields after comm start at field 3 (state); starttime is field 22
  for (int field = 3; field < 22; ++field) {
    p = std::strchr(p, ' ');
    if (p == nullptr) return false;
    ++p;
  }
  starttime = std::strtoull(p, nullptr, 10);
  return true;
}

}  // namespace

pid_t my_pid() noexcept { return g_pid.load(std::memory_order_relaxed); }
std::uint64_t my_starttime() noexcept {
  std::uint64_t s = g_starttime.load(std::memory_order_relaxed);
  if (s == 0) {
    char state = 0;
    if (proc_stat(my_pid(), state, s)) g_starttime.store(s, std::memory_order_relaxed);
  }
  return s;
}

TaskSlot* self() noexcept {
  // The slot must still be this thread's: freed (its thread died? never the caller) or reused, it is not.
  if (t_self && t_self_pid == g_pid.load(std::memory_order_relaxed) && t_self->state.load(std::memory_order_acquire) == 1 &&
      t_self->tid == t_self_tid && t_self->pid == t_self_pid)
    return t_self;
  return nullptr;
}

void set_self(TaskSlot* t) noexcept {
  t_self = t;
  t_self_pid = ::getpid();
  t_self_tid = static_cast<pid_t>(::syscall(SYS_gettid));
}

void enqueue(Registry& r, std::uint32_t& head, TaskSlot& t, bool fifo) noexcept {
  std::uint32_t* link = &head;
  while (*link != kNone) {
    TaskSlot& q = r.tasks[*link];
    if (!fifo && q.prio > t.prio) break;  // RTAI: lower number first; FIFO among equals
    link = &q.next;
  }
  t.next = *link;
  *link = t.index;
}

bool dequeue(Registry& r, std::uint32_t& head, TaskSlot& t) noexcept {
  for (std::uint32_t* link = &head; *link != kNone; link = &r.tasks[*link].next) {
    if (*link == t.index) {
      *link = t.next;
      t.next = kNone;
      return true;
    }
  }
  return false;
}

TaskSlot* pop(Registry& r, std::uint32_t& head) noexcept {
  if (head == kNone) return nullptr;
  TaskSlot& t = r.tasks[head];
  head = t.next;
  t.next = kNone;
  return &t;
}

void prepare_park(TaskSlot& me, WaitKind kind, std::uint32_t obj) noexcept {
  me.granted.store(0, std::memory_order_relaxed);
  me.unblock_req.store(0, std::memory_order_relaxed);
  me.wake_result = static_cast<std::int32_t>(Wake::ok);
  me.wait_kind = static_cast<std::uint32_t>(kind);
  me.wait_obj = obj;
}

Wake park(ShmMutex& lock, TaskSlot& me, std::optional<TimePoint> deadline, bool watch) noexcept {
  // Read the futex word before unlocking: a grant after the unlock changes it, so the wait below
  // returns at once instead of sleeping through the wake-up.
  std::uint32_t seq = me.wake_seq.load(std::memory_order_acquire);
  me.parked.store(1, std::memory_order_release);
  lock.unlock();
  bool interrupted = false;
  Registry* reg = registry_if_open();
  for (;;) {
    if (me.granted.load(std::memory_order_acquire) != 0) break;
    if (me.unblock_req.exchange(0, std::memory_order_acq_rel) != 0) {
      interrupted = true;
      break;
    }
    // Always an absolute timeout: a futex wait without one is restarted after a SA_RESTART signal
    // handler (what signal() installs), with one it returns EINTR, which RTAI reports as RTE_UNBLKD.
    const TimePoint now = monotonic_now();
    if (deadline && now >= *deadline) break;
    TimePoint until = deadline ? *deadline : now + std::chrono::hours(24);
    if (watch && until - now > kReapInterval) until = now + kReapInterval;
    const timespec ts = to_timespec(until);
    const long rc = futex(&me.wake_seq, FUTEX_WAIT_BITSET, seq, &ts, FUTEX_BITSET_MATCH_ANY);
    if (rc != 0 && errno == EINTR) {
      interrupted = me.granted.load(std::memory_order_acquire) == 0;
      break;
    }
    if (rc != 0 && errno == ETIMEDOUT && watch && reg) reap_if_due(*reg);
    seq = me.wake_seq.load(std::memory_order_acquire);
  }
  lock.lock();
  me.parked.store(0, std::memory_order_relaxed);
  if (me.granted.load(std::memory_order_acquire) != 0) {
    me.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
    return static_cast<Wake>(me.wake_result);
  }
  return interrupted ? Wake::unblocked : Wake::timeout;  // caller leaves its queue and clears wait_kind
}

void grant(TaskSlot& t, Wake result) noexcept {
  t.wake_result = static_cast<std::int32_t>(result);
  t.wait_kind = static_cast<std::uint32_t>(WaitKind::none);
  t.granted.store(1, std::memory_order_release);
  t.wake_seq.fetch_add(1, std::memory_order_release);
  futex(&t.wake_seq, FUTEX_WAKE, 1, nullptr, 0);
}

bool request_unblock(TaskSlot& t) noexcept {
  if (t.parked.load(std::memory_order_acquire) == 0) return false;
  t.unblock_req.store(1, std::memory_order_release);
  t.wake_seq.fetch_add(1, std::memory_order_release);
  futex(&t.wake_seq, FUTEX_WAKE, 1, nullptr, 0);
  return true;
}

void apply_prio(TaskSlot& t, int prio) noexcept {
  if (t.prio == prio) return;
  t.prio = prio;
  if (t.hard || t.policy != SCHED_OTHER) {
    sched_param sp{};
    sp.sched_priority = linux_prio(prio);
    ::sched_setscheduler(t.tid, t.hard ? SCHED_FIFO : t.policy, &sp);
  }
}

void poll_notify(Registry& r) noexcept {
  // Pairs with rt_poll: it counts itself in `pollers` (a seq_cst read-modify-write) before reading
  // poll_seq and checking the objects. Reading `pollers` with a read-modify-write too orders the
  // state change before it: either rt_poll's increment comes later and synchronises with this one
  // (it sees the change), or this one sees the poller. (Not a fence: ThreadSanitizer has no fences.)
  if (r.h->pollers.fetch_add(0, std::memory_order_seq_cst) == 0) return;
  r.h->poll_seq.fetch_add(1, std::memory_order_release);
  futex(&r.h->poll_seq, FUTEX_WAKE, INT_MAX, nullptr, 0);
}

long long now_counts() noexcept { return static_cast<long long>(Tsc::read().count); }

Duration counts_to_duration(long long counts) noexcept {
  if (counts < 0) return -Tsc::to_duration(static_cast<std::uint64_t>(-counts));
  return Tsc::to_duration(static_cast<std::uint64_t>(counts));
}

long long duration_to_counts(Duration d) noexcept {
  if (d.count() < 0) return -static_cast<long long>(Tsc::from_duration(-d));
  return static_cast<long long>(Tsc::from_duration(d));
}

TimePoint deadline_at(long long counts) noexcept {
  const long long c0 = now_counts();
  const TimePoint m0 = monotonic_now();
  return m0 + counts_to_duration(counts - c0);
}

TimePoint deadline_after(long long counts) noexcept { return monotonic_now() + counts_to_duration(counts); }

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
  if (t.pid == my_pid()) {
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
template <class T>
T* slot_of(T* table, std::uint32_t n, const void* handle) noexcept {
  if (!handle || !table) return nullptr;
  auto* p = static_cast<const std::byte*>(handle);
  auto* b = reinterpret_cast<const std::byte*>(table);
  if (p < b || p >= b + sizeof(T) * n || static_cast<std::size_t>(p - b) % sizeof(T) != 0) return nullptr;
  T* s = &table[static_cast<std::size_t>(p - b) / sizeof(T)];
  return s->state.load(std::memory_order_acquire) == 1 ? s : nullptr;
}
}  // namespace

TaskSlot* task_of(const void* handle) noexcept {
  Registry* r = g_reg_ptr;
  return r ? slot_of(r->tasks, r->lim.tasks, handle) : nullptr;
}
SemObj* sem_of(const void* handle) noexcept {
  Registry* r = g_reg_ptr;
  return r ? slot_of(r->sems, r->lim.sems, handle) : nullptr;
}
MbxObj* mbx_of(const void* handle) noexcept {
  Registry* r = g_reg_ptr;
  return r ? slot_of(r->mbx, r->lim.mbx, handle) : nullptr;
}

bool name_in_use(Registry& r, std::uint64_t name) noexcept {
  for (std::uint32_t i = 0; i < r.lim.tasks; ++i)
    if (r.tasks[i].state.load(std::memory_order_relaxed) == 1 && r.tasks[i].name == name) return true;
  for (std::uint32_t i = 0; i < r.lim.sems; ++i)
    if (r.sems[i].state.load(std::memory_order_relaxed) == 1 && r.sems[i].name == name) return true;
  for (std::uint32_t i = 0; i < r.lim.mbx; ++i)
    if (r.mbx[i].state.load(std::memory_order_relaxed) == 1 && r.mbx[i].name == name) return true;
  for (std::uint32_t i = 0; i < r.lim.shm; ++i)
    if (r.shm[i].state.load(std::memory_order_relaxed) == 1 && r.shm[i].name == name) return true;
  return false;
}

Creator this_creator() noexcept {
  Creator c{};
  c.pid = my_pid();
  c.starttime = my_starttime();
  return c;
}


bool creator_gone(const Creator& c) noexcept {
  if (c.pid == my_pid()) return false;
  if (c.pid <= 0) return true;
  if (::kill(c.pid, 0) != 0 && errno == ESRCH) return true;
  char state = 0;
  std::uint64_t start = 0;
  if (!proc_stat(c.pid, state, start)) return false;  // exists (kill said so) but unreadable: alive
  if (state == 'Z' || state == 'X') return true;     // killed, not yet reaped: it holds nothing
  return c.starttime != 0 && start != 0 && start != c.starttime;  // pid reused by another process
}

void reap_if_due(Registry& r) noexcept {
  const std::int64_t now = monotonic_now().time_since_epoch().count();
  std::int64_t last = r.h->last_reap_ns.load(std::memory_order_relaxed);
  if (now - last < kReapInterval.count()) return;
  if (!r.h->last_reap_ns.compare_exchange_strong(last, now, std::memory_order_acq_rel)) return;
  reap(r);
}

const std::string& namespace_name() noexcept { return g_namespace; }

}  // namespace reflex::rtai
