// reflex::rtai core: the shared-memory registry behind the RTAI C API (internal header).
// One shm region per namespace holds fixed tables of tasks, semaphores, mailboxes (with a byte
// arena for their buffers) and shm records; the tables are the registry (nam2num names, unique
// across kinds). Every object has a process-shared robust PI mutex; a blocked task parks on a futex
// word in its own slot and is woken by whoever grants it, so waits work across processes and wake
// strictly in queue (priority) order. Offsets and slot indices cross processes, never pointers.
#pragma once

#include <pthread.h>
#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "shared/clock.hpp"

namespace reflex::rtai {

inline constexpr std::uint32_t kLayoutVersion = 1;
inline constexpr std::uint32_t kMaxTasks = 64;
inline constexpr std::uint32_t kMaxSems = 256;
inline constexpr std::uint32_t kMaxMbx = 64;
inline constexpr std::uint32_t kMaxShm = 64;
inline constexpr std::size_t kArenaBytes = 1u << 20;  // all mailbox buffers of a namespace
inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;

enum class SlotState : std::uint32_t { free = 0, live = 1 };
enum class SemKind : std::int32_t { counting = 0, binary = -1, resource = 1 };
enum class Wake : std::int32_t { timeout = -1, ok = 0, removed = 1 };

/// A process-shared, robust, priority-inheriting mutex living in shm. Initialised once when the
/// region is created and never destroyed, so a slot can be reused while late waiters still touch it.
struct ShmMutex {
  pthread_mutex_t m;
  void init() noexcept;
  void lock() noexcept;    // recovers (pthread_mutex_consistent) if the owner died
  void unlock() noexcept;
};

struct TaskSlot {
  std::atomic<std::uint32_t> state;
  std::uint32_t index;
  std::uint64_t name;
  std::int32_t pid;
  std::int32_t tid;
  std::uint64_t starttime;  // of pid, guards against pid reuse
  std::int32_t base_prio;   // RTAI priority given at init
  std::int32_t prio;        // current (inherited) RTAI priority, used for queueing
  std::int32_t policy;      // Linux policy given at init
  std::uint32_t cpus;       // cpus_allowed mask
  std::uint32_t hard;
  std::uint32_t implicit;   // made up for a thread that blocked without rt_task_init
  // Parking (fields written by wakers under the lock of the object the task waits on).
  std::atomic<std::uint32_t> wake_seq;  // futex word
  std::atomic<std::uint32_t> granted;
  std::int32_t wake_result;             // Wake
  std::uint32_t next;                   // link in the queue the task waits in
  // Periodic (only the task itself and rt_task_make_periodic touch these).
  std::uint32_t periodic;
  std::uint32_t overrun_policy;
  std::int64_t start_counts;   // release k is at start_counts + k * period_counts (exact, in counts)
  std::int64_t period_counts;
  std::uint64_t release_index;  // k of the next release
  std::uint64_t releases;
  std::uint64_t overruns;
  TimePoint periodic_since;
  std::int64_t cpu_at_periodic_ns;
  // Intertask messages (under Header::msg_lock).
  std::uint32_t senders_head;   // queue of tasks blocked in rt_send/rt_rpc to this task
  std::uint32_t recv_waiting;
  std::uint32_t recv_filter;    // kNone: any sender
  std::uint32_t recv_from;
  std::uint64_t recv_msg;
  std::uint64_t send_msg;
  std::uint32_t send_rpc;
  std::uint32_t msg_state;      // 0 idle, 1 queued at send_to, 2 waiting for rt_return from send_to
  std::uint32_t send_to;
  std::uint32_t reserved0;
  std::uint64_t reply;
  std::uint8_t reserved[64];
};

struct SemObj {
  std::atomic<std::uint32_t> state;
  std::uint32_t index;
  std::uint64_t name;
  ShmMutex lock;
  std::int32_t count;    // > 0 available, < 0 -(waiters), as in RTAI
  std::int32_t kind;     // SemKind
  std::int32_t restype;  // resource: > 0 recursive waits allowed
  std::int32_t depth;    // resource: recursion depth of the owner
  std::uint32_t fifo;
  std::uint32_t owner;   // resource: owning task slot
  std::uint32_t head;    // waiters
  std::uint32_t reserved0;
  std::uint8_t reserved[32];
};

struct MbxObj {
  std::atomic<std::uint32_t> state;
  std::uint32_t index;
  std::uint64_t name;
  ShmMutex lock;
  SemObj sndsem;          // one sender at a time
  SemObj rcvsem;          // one receiver at a time
  std::uint64_t offset;   // of the buffer in the arena
  std::uint32_t size;
  std::uint32_t rd;       // read position
  std::uint32_t avail;    // bytes in the buffer
  std::uint32_t space_waiter;  // the sender waiting for room (holds sndsem), or kNone
  std::uint32_t data_waiter;   // the receiver waiting for bytes (holds rcvsem), or kNone
  std::uint32_t reserved0;
  std::uint8_t reserved[32];
};

struct ShmRec {
  std::atomic<std::uint32_t> state;
  std::uint32_t index;
  std::uint64_t name;
  std::uint64_t size;
  std::int64_t users;     // rt_shm_alloc calls not yet freed, all processes
  std::uint8_t reserved[32];
};

struct Header {
  std::atomic<std::uint32_t> initialised;  // 1 once the creator set up every mutex (release/acquire)
  std::uint32_t layout_version;
  ShmMutex registry_lock;   // creation, deletion and lookup of named objects
  ShmMutex msg_lock;        // all intertask message state
  std::atomic<std::uint64_t> anon_names;
  std::atomic<std::int64_t> timer_tick_counts;  // 0: oneshot
  std::atomic<std::uint32_t> timer_running;
  std::uint32_t reserved0;
  std::uint8_t reserved[256];
};

struct Layout {
  Header header;
  TaskSlot tasks[kMaxTasks];
  SemObj sems[kMaxSems];
  MbxObj mbx[kMaxMbx];
  ShmRec shm[kMaxShm];
  alignas(64) std::byte arena[kArenaBytes];
};
static_assert(std::is_trivially_copyable_v<TimePoint> && std::is_trivially_copyable_v<Duration>);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free && std::atomic<std::uint64_t>::is_always_lock_free);
static_assert(sizeof(std::atomic<std::uint32_t>) == 4, "futex words must be 32-bit");
static_assert(sizeof(TaskSlot) % 8 == 0 && sizeof(SemObj) % 8 == 0 && sizeof(MbxObj) % 8 == 0);

/// [init-only] The mapped layout of this process's namespace (created or opened on first use; on
/// failure the reason is printed once and nullptr returned).
Layout* layout() noexcept;

/// [rt-safe] The calling thread's task, or nullptr.
TaskSlot* self() noexcept;
/// [non-rt the first time] The calling thread's task, making an implicit one if it has none.
TaskSlot* self_or_implicit() noexcept;

/// [rt-safe] Queue operations (caller holds the lock of the object that owns the queue).
void enqueue(Layout& l, std::uint32_t& head, TaskSlot& t, bool fifo) noexcept;
bool dequeue(Layout& l, std::uint32_t& head, TaskSlot& t) noexcept;  // false if t was not queued
TaskSlot* pop(Layout& l, std::uint32_t& head) noexcept;

/// [rt-safe] Park the caller (lock held, `me.granted` cleared by prepare_park) until granted or
/// `deadline`; returns with the lock held again.
void prepare_park(TaskSlot& me) noexcept;
Wake park(ShmMutex& lock, TaskSlot& me, std::optional<TimePoint> deadline) noexcept;
/// [rt-safe] Wake a parked task (caller holds the lock it parked with).
void grant(TaskSlot& t, Wake result) noexcept;

/// [rt-safe] Counts (TSC ticks, or ns on the monotonic fallback) <-> typed time.
TimePoint counts_to_time(long long counts) noexcept;
long long time_to_counts(TimePoint t) noexcept;
Duration counts_to_duration(long long counts) noexcept;
long long duration_to_counts(Duration d) noexcept;

/// [non-rt] Report a degraded RT set-up: printed once per message; exits when REFLEX_RT_STRICT=1
/// and `fatal_in_strict`. Returns true when strict.
bool strict_mode() noexcept;
void warn_once(const char* key, const char* message) noexcept;

/// [non-rt] CPU time consumed by a task's thread (ns), any process; -1 if unknown.
std::int64_t task_cpu_ns(const TaskSlot& t) noexcept;

/// [rt-safe] Slot <-> handle helpers: validated pointers into this process's mapping.
TaskSlot* task_of(const void* handle) noexcept;
SemObj* sem_of(const void* handle) noexcept;
MbxObj* mbx_of(const void* handle) noexcept;

/// [rt-safe] Whether a live slot (state 1) of `table` carries `name` (caller holds
/// header.registry_lock, so no slot changes state meanwhile).
template <class Slot, std::size_t N>
bool has_live_name(Slot (&table)[N], std::uint64_t name) noexcept {
  for (auto& s : table)
    if (s.state.load() == 1 && s.name == name) return true;
  return false;
}
/// [rt-safe] Whether a task, semaphore or mailbox is registered as `name`: RTAI names form one
/// namespace across kinds (shm blocks are checked by the callers that must, see has_live_name).
inline bool name_of_task_sem_or_mbx(Layout& l, std::uint64_t name) noexcept {
  return has_live_name(l.tasks, name) || has_live_name(l.sems, name) || has_live_name(l.mbx, name);
}

/// [non-rt] Named shm of this process: map an existing object / the name of a mapped address (0).
void* shm_map_existing(unsigned long name) noexcept;
unsigned long shm_name_of(const void* adr) noexcept;
const std::string& namespace_name() noexcept;

/// [rt-safe] Semaphore primitives shared by SEM and the mailbox's internal send/receive turns
/// (the caller's task is made implicitly, [non-rt], the first time a thread without one blocks).
void sem_reset(SemObj& s, int value, int type) noexcept;
int sem_wait(SemObj& s, std::optional<TimePoint> deadline, bool only_if) noexcept;
int sem_signal(SemObj& s) noexcept;

}  // namespace reflex::rtai
