// ShmEvent: a wake-up word that lives in shared memory — a 32-bit counter plus a waiter count, on
// a shared (not process-private) futex, so it works across processes. signal() never blocks and
// makes no syscall when nobody waits; wait() sleeps until the counter moves or an absolute
// reflex::Clock deadline (CLOCK_MONOTONIC epoch) passes. Used for "frame N ready" (capture -> RT
// executive) and for waking soft trackers (dispatcher -> tracker processes).
#pragma once

#include <atomic>
#include <cstdint>

#include "shared/clock.hpp"

namespace reflex {

enum class WaitResult : std::uint8_t {
  changed,    // the counter differs from last_seen (a signal happened since it was read)
  timed_out,  // the deadline passed with the counter still at last_seen
};

/// The shared object itself: place it in a shm region (8 bytes, 4-byte aligned; give it its own
/// cache line if other hot data is near). Zero-filled memory is a valid, unsignalled event.
/// Any number of signallers and waiters, in any processes that map the region.
class ShmEvent {
 public:
  ShmEvent() noexcept = default;
  ShmEvent(const ShmEvent&) = delete;
  ShmEvent& operator=(const ShmEvent&) = delete;

  /// [init-only] Reset in place (before other processes use it).
  void init() noexcept {
    counter_.store(0, std::memory_order_relaxed);
    waiters_.store(0, std::memory_order_relaxed);
  }

  /// [rt-safe] The current counter, to pass to wait() as last_seen. Acquire: what the signaller
  /// wrote before its signal() is visible once this returns the new value.
  std::uint32_t value() const noexcept { return counter_.load(std::memory_order_acquire); }

  /// [rt-safe] Increment the counter and wake every waiter. Never blocks; one FUTEX_WAKE syscall
  /// only when some process is waiting. Returns the new counter value.
  std::uint32_t signal() noexcept;

  /// [rt-safe, blocking] Sleep while the counter equals last_seen, until `deadline` (absolute,
  /// reflex::Clock, i.e. CLOCK_MONOTONIC epoch). Returns at once with `changed` if it already moved,
  /// with `timed_out` if the deadline is already past. Spurious wake-ups and signals (EINTR) are
  /// absorbed: the call returns only one of the two results. (A futex error other than
  /// EAGAIN/EINTR/ETIMEDOUT would be our bug — a bad address; it is reported as timed_out.)
  WaitResult wait(std::uint32_t last_seen, TimePoint deadline) noexcept;

  /// [rt-safe] Number of threads currently inside wait() (for tests and stats).
  std::uint32_t waiters() const noexcept { return waiters_.load(std::memory_order_relaxed); }

 private:
  // counter_ is the futex word. waiters_ lets signal() skip the syscall when nobody sleeps: both
  // sides use seq_cst on the two words (waiter: waiters_++ then load counter_; signaller:
  // counter_++ then load waiters_), so at least one of them sees the other's update.
  std::atomic<std::uint32_t> counter_{0};
  std::atomic<std::uint32_t> waiters_{0};
};
static_assert(sizeof(ShmEvent) == 8);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

}  // namespace reflex
