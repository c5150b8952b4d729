// RT hygiene, in one place: SCHED_FIFO priority, CPU affinity, mlockall with stack/heap
// pre-faulting. Every call reports EPERM with the fix (root, CAP_SYS_NICE, LimitRTPRIO=,
// LimitMEMLOCK=) and, unless strict, lets the caller continue in a best-effort mode that it must
// report in its output (see RtStatus).
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "shared/error.hpp"

namespace reflex::rt {

/// What an RT set-up actually achieved; tools print it so best-effort runs are never mistaken.
struct RtStatus {
  bool fifo = false;          // SCHED_FIFO granted
  int priority = 0;           // granted priority (0 when not FIFO)
  bool memory_locked = false; // mlockall(MCL_CURRENT|MCL_FUTURE) succeeded
  bool pinned = false;        // affinity applied
  std::vector<std::string> warnings;  // one line per degraded item, naming the fix
  bool best_effort() const noexcept { return !warnings.empty(); }
};

/// [init-only] SCHED_FIFO at `priority` (1..99) for the calling thread.
Result<void> set_fifo(int priority);
/// [init-only] SCHED_OTHER for the calling thread.
Result<void> set_normal();
/// [init-only] Pin the calling thread to the CPUs in `cpus` (ids).
Result<void> pin_to_cpus(const std::vector<int>& cpus);
/// [init-only] mlockall(MCL_CURRENT | MCL_FUTURE).
Result<void> lock_memory();
/// [init-only] Touch `bytes` of stack below the caller so later use never page-faults.
void prefault_stack(std::size_t bytes = 256 * 1024) noexcept;
/// [init-only] Allocate, touch and free `bytes` of heap so that malloc's arena is resident
/// (with mlockall MCL_FUTURE and M_TRIM_THRESHOLD/M_MMAP_MAX tuned, it stays resident).
void prefault_heap(std::size_t bytes = 8 * 1024 * 1024) noexcept;

struct RtSetup {
  int priority = 0;          // 0: leave the scheduling policy alone
  std::vector<int> cpus;     // empty: leave affinity alone
  bool lock_memory = true;
  bool strict = false;       // fail instead of degrading
};

/// [init-only] Apply an RtSetup to the calling thread; in strict mode the first failure is
/// returned, otherwise failures become RtStatus::warnings.
Result<RtStatus> apply(const RtSetup& s);

/// [non-rt] The message for an EPERM from sched_setscheduler / mlockall, naming the fix.
std::string privilege_hint(const std::string& what);

}  // namespace reflex::rt
