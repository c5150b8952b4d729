// Shared-memory layout of a running executive ("reflex.exec" v2): a header with one slot per task,
// then per task its ActivationLog (shared/activation.hpp: stats cell + trace ring of the one
// activation record; the task thread is its only writer, ONE outside reader collects) — unless
// the host program gave the task a log of its own (reflex-vision records its hard tasks in the
// pipeline region): then log_offset is 0. Offsets from the payload start, never pointers.
#pragma once

#include <cstddef>
#include <cstdint>

#include "shared/activation.hpp"
#include "shared/clock.hpp"
#include "shared/layout.hpp"

namespace reflex::exec {

inline constexpr char kExecKind[] = "reflex.exec";
inline constexpr std::uint32_t kExecLayoutVersion = 2;
inline constexpr std::size_t kMaxTasks = 16;
inline constexpr std::size_t kNameLen = 32;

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
  std::uint64_t log_offset;          // ActivationLog from the payload start; 0: recorded by the host
  std::uint64_t log_bytes;
  std::uint64_t reserved1;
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

/// Payload size for `tasks` tasks with logs of `cap` records each.
constexpr std::size_t exec_payload_bytes(std::size_t tasks, std::size_t cap) noexcept {
  return align64(sizeof(ExecHeader)) + tasks * ActivationLog::bytes_for(cap);
}

}  // namespace reflex::exec
