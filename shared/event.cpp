// ShmEvent over the Linux futex: FUTEX_WAKE / FUTEX_WAIT_BITSET without FUTEX_PRIVATE_FLAG (the
// word is in memory shared between processes), absolute CLOCK_MONOTONIC timeouts (no
// FUTEX_CLOCK_REALTIME). glibc has no futex() wrapper, hence syscall(2).
#include "shared/event.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>

namespace reflex {

namespace {

long futex(std::atomic<std::uint32_t>* word, int op, std::uint32_t val, const timespec* ts,
           std::uint32_t val3) noexcept {
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
  return ::syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(word), op, val, ts, nullptr, val3);
}

timespec to_timespec(TimePoint t) noexcept {
  const auto ns = t.time_since_epoch().count();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  return ts;
}

}  // namespace

std::uint32_t ShmEvent::signal() noexcept {
  // seq_cst RMW; pairs with the waiter's seq_cst waiters_ increment + counter_ load (see header).
  // It is also a release for value()/wait() readers: data written before signal() is visible to
  // whoever observes the new counter with acquire.
  const std::uint32_t now = counter_.fetch_add(1, std::memory_order_seq_cst) + 1;
  if (waiters_.load(std::memory_order_seq_cst) != 0)
    (void)futex(&counter_, FUTEX_WAKE, static_cast<std::uint32_t>(INT_MAX), nullptr, 0);
  return now;
}

WaitResult ShmEvent::wait(std::uint32_t last_seen, TimePoint deadline) noexcept {
  if (counter_.load(std::memory_order_acquire) != last_seen) return WaitResult::changed;
  // Deadlines are compared against CLOCK_MONOTONIC directly (the futex's clock), not Clock::now(),
  // so that a TSC calibration offset can never make us spin or return early.
  if (deadline <= monotonic_now()) return WaitResult::timed_out;
  const timespec ts = to_timespec(deadline);
  waiters_.fetch_add(1, std::memory_order_seq_cst);
  WaitResult result = WaitResult::timed_out;
  for (;;) {
    if (counter_.load(std::memory_order_seq_cst) != last_seen) {
      result = WaitResult::changed;
      break;
    }
    // The kernel re-checks *word == last_seen atomically with queueing us (EAGAIN otherwise).
    const long rc = futex(&counter_, FUTEX_WAIT_BITSET, last_seen, &ts, FUTEX_BITSET_MATCH_ANY);
    if (rc != 0 && errno == ETIMEDOUT) {
      result = counter_.load(std::memory_order_acquire) != last_seen ? WaitResult::changed : WaitResult::timed_out;
      break;
    }
    // rc == 0 (woken, maybe spuriously), EAGAIN (already changed), EINTR (a signal): re-check.
    // Any other errno (EFAULT, EINVAL, ENOSYS) is our bug: do not spin, report timed_out.
    if (rc != 0 && errno != EAGAIN && errno != EINTR) break;
  }
  // No fence needed: `changed` is only reported after a seq_cst/acquire load of counter_ that read
  // the signaller's RMW, so its earlier writes are visible to the caller.
  waiters_.fetch_sub(1, std::memory_order_relaxed);
  return result;
}

}  // namespace reflex
