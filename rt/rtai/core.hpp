// reflex::rtai core: the shared-memory registry behind the RTAI C API (internal header).
// One shm region per namespace holds tables of tasks, semaphores, mailboxes and shm records, a
// byte arena for mailbox buffers and a message staging area per task; their sizes are fixed when the
// namespace is created (defaults below, env REFLEX_RTAI_* to change) and read back by every opener.
// Design note, who owns what:
//  - every object has a process-shared robust mutex; a blocked task parks on the futex word in its
//    own slot and is woken by whoever grants it (queue order = RTAI priority, or FIFO);
//  - every task slot has a robust "life" mutex its thread holds while the task lives: the kernel
//    marks it OWNER_DIED when the thread or its process dies (kill -9 included), so a dead task is
//    seen without a syscall and reclaimed (its queue places, turns and partners released);
//  - semaphores, mailboxes and shm blocks record the creating process; they are freed when that
//    process is gone (checked on lookup/creation and by the periodic reaper of blocked waiters).
// Offsets and slot indices cross processes, never pointers.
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

inline constexpr std::uint32_t kLayoutVersion = 3;  // bump with every change of the structs below
inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;

/// Sizes of a namespace, fixed at its creation. [init-only] limits_from_env() reads
/// REFLEX_RTAI_MAX_TASKS, _MAX_SEMS, _MAX_MBX, _MAX_SHM, _MBX_ARENA (bytes), _MSG_BYTES.
struct Limits {
  std::uint32_t tasks = 256;
  std::uint32_t sems = 2048;
  std::uint32_t mbx = 256;
  std::uint32_t shm = 256;
  std::uint64_t arena_bytes = 4u << 20;  // all mailbox buffers of the namespace
  std::uint32_t msg_bytes = 1024;        // per task: staging of extended messages between processes
};
Limits limits_from_env() noexcept;

enum class Wake : std::int32_t { ok = 0, timeout = 1, removed = 2, unblocked = 3 };

/// What a parked task waits in (for reclaim, deletion and rt_task_masked_unblock).
enum class WaitKind : std::uint32_t { none = 0, sem, cond, mbx_data, mbx_space, msg_send, msg_return, msg_receive,
                                      sleep, suspend, poll, bits };

/// A process-shared robust mutex in shm (priority inheritance optional). Initialised once when the
/// region is created and never destroyed, so a slot can be reused while late waiters still touch it.
struct ShmMutex {
  pthread_mutex_t m;
  void init(bool priority_inherit) noexcept;
  void lock() noexcept;    // recovers (pthread_mutex_consistent) if the owner died
  void unlock() noexcept;
  /// [rt-safe] The owner died holding it (kernel robust-futex contract: FUTEX_OWNER_DIED in the word).
  bool owner_died() const noexcept;
};

/// The process that created an object (objects of a dead process are freed).
struct Creator {
  std::int32_t pid;
  std::uint32_t reserved;
  std::uint64_t starttime;
};

struct TaskSlot {
  std::atomic<std::uint32_t> state;  // 0 free, 1 live
  std::uint32_t index;
  std::uint64_t name;
  std::int32_t pid;
  std::int32_t tid;
  std::uint64_t starttime;
  ShmMutex life;            // held by the task's thread while the task lives
  ShmMutex self_lock;       // sleeps, suspension, periodic waits of this task
  std::int32_t base_prio;   // RTAI priority given at init
  std::int32_t prio;        // current (inherited) RTAI priority, used for queueing
  std::int32_t policy;      // Linux policy given at init
  std::uint32_t cpus;       // cpus_allowed mask
  std::uint32_t hard;
  std::uint32_t implicit;   // made up for a thread that blocked without rt_task_init
  std::uint32_t usp_flags, usp_flags_mask;
  std::int32_t max_msg_size;
  std::uint32_t reserved0;
  // Parking (written by wakers under the lock of the object the task waits on).
  std::atomic<std::uint32_t> wake_seq;  // futex word
  std::atomic<std::uint32_t> granted;
  std::atomic<std::uint32_t> parked;
  std::atomic<std::uint32_t> unblock_req;  // rt_task_masked_unblock asked this parked task to return
  std::int32_t wake_result;             // Wake
  std::uint32_t next;                   // link in the queue the task waits in
  std::uint32_t wait_kind;              // WaitKind
  std::uint32_t wait_obj;               // sem ref, mailbox or task index
  // Suspension (under self_lock).
  std::int32_t suspdepth;
  std::uint32_t reserved1;
  // Periodic (the task itself and rt_task_make_periodic, under self_lock).
  std::uint32_t periodic;
  std::uint32_t overrun_policy;
  std::int64_t resume_counts;   // RTAI periodic_resume_time: the last release, in counts
  std::int64_t period_counts;
  std::uint64_t releases;
  std::uint64_t overruns;
  std::int64_t periodic_since_counts;  // the task's start (rt_get_exectime's exectime[1])
  std::int64_t cpu_at_periodic_ns;     // CPU time of its thread then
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
  std::uint32_t x_kind;         // 0 plain, 1 rpcx, 2 sendx
  std::uint64_t reply;
  // Extended messages: the sender's buffers (addresses in the sender's process) and sizes.
  std::uint64_t x_sbuf, x_rbuf;
  std::int32_t x_ssize, x_rsize;
  std::int32_t x_staged;        // bytes of the request copied to this task's staging area
  std::int32_t x_reply_len;     // bytes of the reply a receiver in another process staged
  // rt_bits_wait: what the task waits for (under the bits object's lock).
  std::int32_t bits_testfun;
  std::uint32_t reserved2;
  std::uint64_t bits_testmasks;
  std::uint8_t reserved[64];
};

enum class SemKind : std::int32_t { counting = 0, binary = -1, resource = 1 };

struct SemObj {
  std::atomic<std::uint32_t> state;
  std::uint32_t ref;     // sem ref: index in the table, or kMbxRefBase + 2*mailbox + (0 send | 1 receive)
  std::uint64_t name;
  ShmMutex lock;
  Creator creator;
  std::int32_t count;    // > 0 available, < 0 -(waiters), as in RTAI
  std::int32_t kind;     // SemKind
  std::int32_t restype;  // resource: RESEM_RECURS (1), RESEM_BINSEM (0), RESEM_CHEKWT (-1)
  std::int32_t depth;    // resource: recursion depth of the owner
  std::uint32_t fifo;
  std::uint32_t owner;   // resource and mailbox turns: owning task slot
  std::uint32_t head;    // waiters
  std::uint32_t turn;    // a mailbox's send or receive turn: owner tracked for dead-holder release
  std::int32_t barrier;  // rt_sem_wait_barrier: its size once used as a barrier
  std::int32_t named_refs;  // rt_named_sem_init users; 0 for plain objects
  std::uint32_t is_bits;    // an RTAI event-flags object (rtai_bits.h) living in the semaphore table
  std::uint32_t reserved0;
  std::uint64_t bits_mask;
  std::uint8_t reserved[32];
};

struct MbxObj {
  std::atomic<std::uint32_t> state;
  std::uint32_t index;
  std::uint64_t name;
  ShmMutex lock;
  Creator creator;
  SemObj sndsem;          // one sender at a time
  SemObj rcvsem;          // one receiver at a time
  std::uint64_t offset;   // of the buffer in the arena
  std::uint32_t size;
  std::uint32_t rd;       // read position
  std::uint32_t avail;    // bytes in the buffer
  std::uint32_t space_waiter;  // the sender waiting for room (holds sndsem), or kNone
  std::uint32_t data_waiter;   // the receiver waiting for bytes (holds rcvsem), or kNone
  std::int32_t named_refs;
  std::uint8_t reserved[32];
};

inline constexpr std::uint32_t kShmUsers = 16;

/// A named shm block; it lives while some process holds an allocation of it (RTAI: while mapped).
struct ShmRec {
  std::atomic<std::uint32_t> state;
  std::uint32_t index;
  std::uint64_t name;
  std::uint64_t size;
  struct User {
    Creator proc;          // a process holding allocations (pid 0: entry unused)
    std::int64_t count;    // its rt_shm_alloc calls not yet freed
  } users[kShmUsers];
  std::uint32_t heap;      // 1: created by rt_heap_open (carries an allocator)
  std::uint32_t reserved0;
  std::uint8_t reserved[24];
};

struct Header {
  std::atomic<std::uint32_t> initialised;  // 1 once the creator set up every mutex (release/acquire)
  std::uint32_t layout_version;
  Limits limits;
  std::uint64_t off_tasks, off_sems, off_mbx, off_shm, off_arena, off_msg, total_bytes;
  ShmMutex registry_lock;   // creation, deletion and lookup of named objects
  ShmMutex msg_lock;        // all intertask message state
  std::atomic<std::uint64_t> anon_names;
  std::atomic<std::int64_t> timer_tick_counts;  // 0: oneshot
  std::atomic<std::uint32_t> timer_running;
  std::atomic<std::uint32_t> poll_seq;     // futex word of rt_poll waiters
  std::atomic<std::uint32_t> pollers;
  std::uint32_t reserved0;
  std::atomic<std::int64_t> last_reap_ns;
  std::uint8_t reserved[256];
};

/// This process's view of a namespace: the header and its tables (pointers into this mapping).
struct Registry {
  Header* h = nullptr;
  TaskSlot* tasks = nullptr;
  SemObj* sems = nullptr;
  MbxObj* mbx = nullptr;
  ShmRec* shm = nullptr;
  std::byte* arena = nullptr;
  std::byte* msgbuf = nullptr;
  Limits lim;
  std::uint32_t mbx_ref_base() const noexcept { return lim.sems; }
  /// [rt-safe] A semaphore by ref (table entry or a mailbox's internal turn), nullptr if out of range.
  SemObj* sem_by_ref(std::uint32_t ref) const noexcept;
  std::byte* stage(const TaskSlot& t) const noexcept { return msgbuf + std::size_t{t.index} * lim.msg_bytes; }
};

/// [init-only] The mapped registry of this process's namespace (created or opened on first use;
/// on failure the reason is printed once and nullptr returned).
Registry* registry() noexcept;
/// [rt-safe] The registry if already opened, else nullptr (never opens).
Registry* registry_if_open() noexcept;

/// [rt-safe] The calling thread's task, or nullptr.
TaskSlot* self() noexcept;
/// [non-rt the first time] The calling thread's task, making an implicit one if it has none.
TaskSlot* self_or_implicit() noexcept;
void set_self(TaskSlot* t) noexcept;
/// [rt-safe] This process's pid (cached; refreshed after fork).
pid_t my_pid() noexcept;
std::uint64_t my_starttime() noexcept;  // of this process, for Creator / TaskSlot

/// [rt-safe] The task's thread or process died (its life mutex was left OWNER_DIED).
inline bool task_dead(const TaskSlot& t) noexcept { return t.life.owner_died(); }
/// [non-rt] Reclaim a dead task: leave every queue, release its turns, resources and partners, free
/// the slot. False if it is not dead or another thread reclaims it. Call with no object lock held.
bool reclaim_task(Registry& r, TaskSlot& t) noexcept;
/// [non-rt] What a task leaves behind when it ends (dead, or deleting itself): its queue place,
/// its message partners (they return RTE_OBJREM) and the turns/resources it owns.
void forget_task(Registry& r, TaskSlot& t) noexcept;
/// [non-rt] Before creating an object called `name`: free a holder of the name that is dead (a
/// task whose thread died, an object whose creating process is gone).
void free_dead_holder(Registry& r, std::uint64_t name) noexcept;
/// [non-rt] Free every dead task and every object whose creating process is gone.
void reap(Registry& r) noexcept;
/// [non-rt] reap(), at most once per reap interval across the namespace (blocked waiters call it).
void reap_if_due(Registry& r) noexcept;
/// [non-rt] Whether the process that created an object is gone.
bool creator_gone(const Creator& c) noexcept;
Creator this_creator() noexcept;

/// [rt-safe] Queue operations (caller holds the lock of the object that owns the queue).
void enqueue(Registry& r, std::uint32_t& head, TaskSlot& t, bool fifo) noexcept;
bool dequeue(Registry& r, std::uint32_t& head, TaskSlot& t) noexcept;  // false if t was not queued
TaskSlot* pop(Registry& r, std::uint32_t& head) noexcept;

/// [rt-safe] Park the caller (lock held; prepare_park() called under it) until granted, `deadline`,
/// a signal handled by this thread or rt_task_masked_unblock; returns with the lock held again.
/// `watch`: what the caller waits for is held by other tasks, so every reap interval the wait
/// checks for dead holders (reap_if_due). Returns Wake::timeout / unblocked when not granted (the
/// caller then leaves the queue it is in).
void prepare_park(TaskSlot& me, WaitKind kind, std::uint32_t obj) noexcept;
Wake park(ShmMutex& lock, TaskSlot& me, std::optional<TimePoint> deadline, bool watch) noexcept;
/// [rt-safe] Wake a parked task (caller holds the lock it parked with).
void grant(TaskSlot& t, Wake result) noexcept;
/// [rt-safe] Ask a parked task to return RTE_UNBLKD (rt_task_masked_unblock); false if not parked.
bool request_unblock(TaskSlot& t) noexcept;

/// [rt-safe] At a waiting point of the caller: honour FORCE_SOFT and a suspension asked by another task.
void honour_requests(TaskSlot& me) noexcept;

/// [rt-safe] RTAI's LXRT priority mapping, the one place it is written: Linux priority 99 - prio,
/// clamped to 1..99 (RTAI 0 is the most urgent).
inline int linux_prio(int rtai_prio) noexcept {
  const int p = 99 - rtai_prio;
  return p < 1 ? 1 : (p > 99 ? 99 : p);
}

/// [rt-safe] Set a task's current (inherited) RTAI priority, and its thread's Linux priority when
/// it runs SCHED_FIFO/RR (by tid, any process; needs privileges, else only the queue order changes).
void apply_prio(TaskSlot& t, int prio) noexcept;

/// [rt-safe] rt_poll support: state that pollers watch changed (one atomic read-modify-write when nobody polls).
void poll_notify(Registry& r) noexcept;

/// [rt-safe] Counts (TSC ticks, or ns on the monotonic fallback) <-> typed time. A deadline in
/// counts is converted relative to now (both clocks read together), so the shared TSC calibration's
/// offset from CLOCK_MONOTONIC never shifts a sleep.
long long now_counts() noexcept;
Duration counts_to_duration(long long counts) noexcept;
long long duration_to_counts(Duration d) noexcept;
TimePoint deadline_at(long long counts) noexcept;     // absolute counts -> CLOCK_MONOTONIC deadline
TimePoint deadline_after(long long counts) noexcept;  // relative counts -> CLOCK_MONOTONIC deadline

/// [non-rt] Report a degraded RT set-up: printed once per key. strict_mode(): REFLEX_RT_STRICT=1.
bool strict_mode() noexcept;
void warn_once(const char* key, const char* message) noexcept;

/// [non-rt] CPU time consumed by a task's thread (ns), any process; -1 if unknown.
std::int64_t task_cpu_ns(const TaskSlot& t) noexcept;

/// [rt-safe] Handle -> slot: validated pointers into this process's mapping (nullptr if invalid).
TaskSlot* task_of(const void* handle) noexcept;  // live tasks only
SemObj* sem_of(const void* handle) noexcept;     // live semaphores only
MbxObj* mbx_of(const void* handle) noexcept;     // live mailboxes only

/// [rt-safe] Whether a live object of any kind carries `name` (caller holds registry_lock).
bool name_in_use(Registry& r, std::uint64_t name) noexcept;

/// [non-rt] Named shm of this process: map an existing block without taking a reference / the
/// name of a mapped address (0). free_process_mappings: forget this process's maps of `name`.
void* shm_map_borrowed(unsigned long name) noexcept;
unsigned long shm_name_of(const void* adr) noexcept;
void shm_delete_record(Registry& r, ShmRec& s) noexcept;  // caller holds registry_lock
/// [rt-safe] The first-fit heap of rt_heap_open, laid out in `size` bytes at `base` (process-shared,
/// its own robust lock; offsets inside, so every process's mapping of the block can use it).
void block_heap_init(void* base, std::uint64_t size) noexcept;
void* block_heap_alloc(void* base, std::uint64_t n) noexcept;
void block_heap_free(void* base, void* p) noexcept;
const std::string& namespace_name() noexcept;

/// [rt-safe] Semaphore primitives shared by SEM, CND, barriers and the mailboxes' turns.
void sem_reset(SemObj& s, int value, int type) noexcept;
/// Returns RTAI's value: the count (taken), <= 0 for an _if that did not take it, or an RTE_* code.
int sem_wait(SemObj& s, std::optional<TimePoint> deadline, bool only_if) noexcept;
int sem_signal(SemObj& s) noexcept;
/// Release a turn or resource semaphore on behalf of `owner` (dead-holder reclaim).
void sem_release_for(Registry& r, SemObj& s, std::uint32_t owner) noexcept;
/// Remove `t` from s's queue (lock held), restoring the count if it was a waiter. False if absent.
bool sem_unqueue(Registry& r, SemObj& s, TaskSlot& t) noexcept;
void sem_kill(Registry& r, SemObj& s) noexcept;  // waiters return RTE_OBJREM
void mbx_kill(Registry& r, MbxObj& m) noexcept;  // caller holds registry_lock
/// Remove a dead or deleted task from the message state of everybody (msg_lock taken inside).
void msg_forget_task(Registry& r, TaskSlot& t) noexcept;

}  // namespace reflex::rtai
