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
#include "shared/latest_cell.hpp"  // detail::seq_fence_*: the seqlock fences (TSan: ordered words instead)

namespace reflex {

/// Release::flags.
inline constexpr std::uint16_t kReleaseHeld = 1u << 0;           // waited for its predecessors after it was due
inline constexpr std::uint16_t kReleaseTimingChanged = 1u << 1;  // its period / phase / deadline changed at this release

/// One release of a soft process, pushed by the dispatcher.
struct Release {
  TimePoint at{};                    // when the dispatcher released it
  std::uint64_t seq = 0;             // this process's release number (1, 2, ...) = pushed_seq after the push
  std::uint32_t skipped_before = 0;  // releases dropped (busy, ring full) just before this one
  std::uint16_t flags = 0;           // kRelease*
  std::uint16_t period = 0;          // the process's period in frames at this release (0: not given)
  TimePoint deadline{};              // its deadline (TimePoint{}: not given)
};
static_assert(sizeof(Release) == 32);
static_assert(std::is_trivially_copyable_v<Release>);

struct alignas(64) DispatchSlot {
  // The dispatcher (one producer: its camera's executive task).
  std::atomic<std::uint64_t> pushed_seq;   // releases pushed so far
  std::atomic<std::uint64_t> released;     // times the dispatcher found it due
  std::atomic<std::uint64_t> dropped;      // due but dropped: busy (skip policy) or ring full
  std::atomic<std::uint64_t> held;         // due while a predecessor had not finished: released later
  std::atomic<std::uint64_t> timing_changes;  // on-line period / phase / deadline changes applied
  std::uint8_t reserved0[64 - 40];
  // The process.
  alignas(64) std::atomic<std::uint64_t> done_seq;  // seq of the last release it completed
  std::uint8_t reserved1[64 - 8];
  // Wake-up of the process (the dispatcher signals after a push; the supervisor's stop too).
  alignas(64) ShmEvent wake;
  std::uint8_t reserved2[64 - sizeof(ShmEvent)];
};
static_assert(sizeof(DispatchSlot) == 192);

/// An on-line change of a process's timing, posted by the supervisor (a command, PMAN_msgupd on the
/// published PMAN table) and taken by the dispatcher at its next frame: a one-slot seqlock over
/// atomic words (the newest request wins). Periods and phases in frames, the deadline in us.
struct TimingMailbox {
  std::atomic<std::uint32_t> seq;          // odd while written; +2 per request
  std::atomic<std::uint32_t> fields;       // dispatch::TimingField bits
  std::atomic<std::uint32_t> next;         // 1: at the process's next activation, 0: now
  std::atomic<std::uint32_t> period, phase, deadline_us;

  /// [non-rt] One writer. Pairs with take(): the words are visible before the even seq.
  void post(std::uint32_t f, bool at_next, std::uint32_t per, std::uint32_t ph, std::uint32_t ddl) noexcept {
    const auto s = seq.load(std::memory_order_relaxed);
    seq.store(s + 1, std::memory_order_relaxed);
    detail::seq_fence_release();
    fields.store(f, detail::kSeqWordStore);
    next.store(at_next ? 1u : 0u, detail::kSeqWordStore);
    period.store(per, detail::kSeqWordStore);
    phase.store(ph, detail::kSeqWordStore);
    deadline_us.store(ddl, detail::kSeqWordStore);
    seq.store(s + 2, std::memory_order_release);
  }
};
static_assert(sizeof(TimingMailbox) == 24 && std::atomic<std::uint32_t>::is_always_lock_free);

}  // namespace reflex
