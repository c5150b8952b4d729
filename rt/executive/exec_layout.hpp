// Shared-memory layout of a running executive ("reflex.exec" v1): a header with one slot per task,
// then per task a latest-value stats cell (shared/latest_cell.hpp; the task thread is its only
// writer) and a trace ring of TraceRecord (shared/spsc_ring.hpp; the task thread produces, ONE
// outside reader consumes). Offsets from the payload start, never pointers; static_assert'ed.
#pragma once

#include <cstddef>
#include <cstdint>

#include "shared/clock.hpp"
#include "shared/latest_cell.hpp"
#include "shared/spsc_ring.hpp"
#include "shared/stats.hpp"

namespace reflex::exec {

inline constexpr char kExecKind[] = "reflex.exec";
inline constexpr std::uint32_t kExecLayoutVersion = 1;
inline constexpr std::size_t kMaxTasks = 16;
inline constexpr std::size_t kNameLen = 32;

enum TraceFlags : std::uint8_t {
  kTraceOverrun = 1,       // the release had already passed when the wait began (periodic) / events were coalesced
  kTraceDeadlineMiss = 2,  // ended after release + deadline, or released by the watchdog
  kTraceWatchdog = 4,      // released by the watchdog (no event before it)
};

/// One activation. Stamps are CLOCK_MONOTONIC-epoch Clock time points.
struct TraceRecord {
  TimePoint release;
  TimePoint start;
  TimePoint end;
  std::uint64_t index;       // activation number of this task
  std::uint64_t user_value;  // what the body set in TaskContext::user_value (the frame sequence used)
  std::uint64_t event_seq;   // event counter that released it (event tasks)
  std::uint32_t missed;      // releases already passed at the wait / events coalesced (saturated)
  std::uint8_t kind;         // ActivationKind
  std::uint8_t flags;        // TraceFlags
  std::uint16_t task;        // task slot index
  std::uint8_t reserved[8];
};
static_assert(sizeof(TraceRecord) == 64);
static_assert(std::is_trivially_copyable_v<TraceRecord>);

/// Per-task statistics, published after every activation (LatestCell: readers never block it).
struct TaskStats {
  std::uint64_t activations = 0;
  std::uint64_t overruns = 0;        // activations whose release had passed before the wait (or events coalesced)
  std::uint64_t misses = 0;          // deadline misses, watchdog releases included
  std::uint64_t watchdog = 0;        // activations released by the watchdog
  std::uint64_t trace_dropped = 0;   // trace records lost because nobody drained the ring
  std::uint64_t last_user_value = 0;
  OnlineStats response;              // end - release
  OnlineStats latency;               // start - release (release jitter as the body sees it)
  OnlineStats inter_activation;      // start(k) - start(k-1)
  TimePoint last_end{};
};
static_assert(std::is_trivially_copyable_v<TaskStats>);

struct TaskSlot {
  char name[kNameLen];
  char module[kNameLen];
  std::int32_t priority;
  std::int32_t cpu;
  std::uint8_t release;              // 0 periodic, 1 event
  std::uint8_t best_effort;          // this task's thread did not get SCHED_FIFO / pinning
  std::uint8_t reserved0[6];
  Duration period;
  Duration deadline;
  Duration watchdog;
  std::uint64_t stats_offset;        // LatestCell<TaskStats>, from the payload start
  std::uint64_t trace_offset;        // SpscRing<TraceRecord>, from the payload start
  std::uint64_t trace_bytes;
  std::uint8_t reserved[64];
};
static_assert(sizeof(TaskSlot) == 2 * kNameLen + 16 + 3 * 8 + 3 * 8 + 64);

struct alignas(64) ExecHeader {
  std::uint32_t task_count;
  std::uint32_t trace_capacity;
  std::int32_t pid;
  std::uint8_t best_effort;          // the process ran degraded (see the executive's hygiene report)
  std::uint8_t strict;
  std::uint8_t running;              // 1 between start() and stop()
  std::uint8_t reserved0;
  TimePoint started;
  std::uint8_t reserved[40];
  TaskSlot tasks[kMaxTasks];
};
static_assert(offsetof(ExecHeader, tasks) == 64);

constexpr std::size_t align64(std::size_t n) noexcept { return (n + 63) / 64 * 64; }
constexpr std::size_t stats_cell_bytes() noexcept { return align64(LatestCell<TaskStats>::bytes()); }
constexpr std::size_t trace_ring_bytes(std::size_t cap) noexcept { return align64(SpscRing<TraceRecord>::bytes_for(cap)); }
/// Payload size for `tasks` tasks with rings of `cap` records.
constexpr std::size_t exec_payload_bytes(std::size_t tasks, std::size_t cap) noexcept {
  return align64(sizeof(ExecHeader)) + tasks * (stats_cell_bytes() + trace_ring_bytes(cap));
}

}  // namespace reflex::exec
