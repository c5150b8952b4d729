// The PMAN process table in shared memory: CAMBADA's PROC_TABLE_TYPE first (so `p_table` points at
// exactly what CAMBADA code reads), then reflex's extension (the lock, the 64-bit tick, per-process
// release times, pending timing changes and counters), then the QoS data of every process (fixed
// slots: PROC_qosdata is an offset into them, as in CAMBADA). One region per key, named
// "<prefix>0x<key>" (prefix $REFLEX_PMAN_PREFIX or "reflex.pman."), created by the master.
// Offsets only; nothing read from the region is used as an index before it is range-checked.
#pragma once

#include <pthread.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "linux_side/pman/include/pman.h"
#include "rt/dispatch/timing_change.hpp"

namespace reflex::pman {

inline constexpr char kKind[] = "reflex.pman";
inline constexpr std::uint32_t kLayoutVersion = 1;
inline constexpr std::uint32_t kMagic = 0x504d414e;  // "PMAN"
inline constexpr std::size_t kQosSlot = 256;         // QoS bytes per process (CAMBADA: an int priority)

/// Per process, beside its PROC_TYPE entry.
struct ProcExt {
  std::int64_t release_ns;            // CLOCK_MONOTONIC of the last release (0: never)
  std::int64_t finish_ns;             // of the last epilogue
  dispatch::PendingTiming pending;    // PMAN_msgupd(..., PMAN_UPD_ONNEXTACT)
  std::uint8_t miss_counted;          // this instance's deadline miss is counted
  std::uint8_t qos_now;               // PMAN_QoSupd(IMEDIATE) from a non-master: at the next tick
  std::uint8_t reserved0[2];
  std::uint32_t timing_changes;       // applied PMAN_msgupd changes
  std::uint32_t qos_updates;          // QoS function calls
  std::uint32_t overruns;             // due again while its instance was still running
  std::uint32_t precedence_waits;     // activations that had to wait for predecessors
  std::uint32_t epilogues;            // PMAN_epilogue calls (a futex word: reflex-vision's host waits on it)
  std::uint32_t reserved1;
};
static_assert(std::is_trivially_copyable_v<ProcExt>);

struct alignas(64) TableExt {
  std::uint32_t magic;                // kMagic once initialised
  std::uint32_t qos_size;             // PMAN_init's QoSdata_sz
  std::int32_t shm_key, sem_key;
  std::int32_t master_pid;
  std::uint32_t reserved0;
  pthread_mutex_t lock;               // process-shared, robust
  std::uint64_t ticks;                // PMAN_tick count (PROC_TABLE_TYPE::ticks is its int copy)
  std::uint64_t trace_overwritten;    // trace events lost because the ring was full
  std::uint8_t reserved[64];
  ProcExt proc[PROC_TABLE_SIZE];
};

struct Layout {
  PROC_TABLE_TYPE table;              // what p_table points at
  TableExt ext;
  alignas(64) unsigned char qos[PROC_TABLE_SIZE][kQosSlot];
};
static_assert(offsetof(Layout, table) == 0, "p_table is the region's payload");
static_assert(std::is_standard_layout_v<Layout>);

inline Layout* layout_of(PROC_TABLE_TYPE* t) noexcept { return reinterpret_cast<Layout*>(t); }
inline const Layout* layout_of(const PROC_TABLE_TYPE* t) noexcept { return reinterpret_cast<const Layout*>(t); }
inline int qos_offset(int pindex) noexcept {
  return static_cast<int>(offsetof(Layout, qos) + static_cast<std::size_t>(pindex) * kQosSlot);
}

}  // namespace reflex::pman
