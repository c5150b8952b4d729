// What the dispatcher (rt/dispatch, inside the RT executive) and one soft process share: the
// ring of releases it pushes (Release records, SpscRing) and this slot — the dispatcher's
// counters on one cache line, the process's completion word on another, its wake-up event on a
// third. A process is busy while pushed_seq > done_seq: the overload policy is decided from that,
// without a lock. Layout in shared memory; versioned with the region that holds it.
#pragma once

#include <atomic>
#include <cstdint>
#include <type_traits>

#include "shared/clock.hpp"
#include "shared/event.hpp"

namespace reflex {

/// One release of a soft process, pushed by the dispatcher.
struct Release {
  TimePoint at{};                    // when the dispatcher released it
  std::uint64_t seq = 0;             // this process's release number (1, 2, ...) = pushed_seq after the push
  std::uint32_t skipped_before = 0;  // releases dropped (busy, ring full) just before this one
  std::uint32_t reserved0 = 0;
  std::uint64_t reserved1 = 0;
};
static_assert(sizeof(Release) == 32);
static_assert(std::is_trivially_copyable_v<Release>);

struct alignas(64) DispatchSlot {
  // The dispatcher (one producer: its camera's executive task).
  std::atomic<std::uint64_t> pushed_seq;   // releases pushed so far
  std::atomic<std::uint64_t> released;     // times the dispatcher found it due
  std::atomic<std::uint64_t> dropped;      // due but dropped: busy (skip policy) or ring full
  std::uint8_t reserved0[64 - 24];
  // The process.
  alignas(64) std::atomic<std::uint64_t> done_seq;  // seq of the last release it completed
  std::uint8_t reserved1[64 - 8];
  // Wake-up of the process (the dispatcher signals after a push; the supervisor's stop too).
  alignas(64) ShmEvent wake;
  std::uint8_t reserved2[64 - sizeof(ShmEvent)];
};
static_assert(sizeof(DispatchSlot) == 192);

}  // namespace reflex
