// PeriodicTimer: absolute-deadline periodic releases on Clock (clock_nanosleep TIMER_ABSTIME on
// CLOCK_MONOTONIC, which is Clock's epoch). Releases never drift: release k = first + k*period.
// A late wake-up is an overrun, always counted: with OverrunPolicy::catch_up each missed release is
// returned one by one (RTAI's rt_task_wait_period); with skip the timer jumps to the next release
// in the future and reports how many were missed (Xenomai's overruns_r).
#pragma once

#include <cstdint>

#include "shared/clock.hpp"

namespace reflex::rt {

enum class OverrunPolicy : std::uint8_t { catch_up, skip };

struct WaitResult {
  TimePoint release;        // the release this wait returned for
  // CLOCK_MONOTONIC read right after the kernel woke us (or, when no sleep was needed, when the
  // wait found the release passed): woke - release is the wake-up latency cyclictest measures.
  TimePoint woke;
  // Releases that had already passed when the wait began (0 = on time). catch_up returns the
  // oldest of them (the others follow, one per call); skip returns the newest and drops the rest.
  std::uint64_t missed = 0;
  bool late() const noexcept { return missed != 0; }
};

class PeriodicTimer {
 public:
  PeriodicTimer() = default;
  /// [rt-safe] First release at `first`, then every `period` (> 0).
  PeriodicTimer(TimePoint first, Duration period, OverrunPolicy policy = OverrunPolicy::catch_up) noexcept
      : next_(first), period_(period), policy_(policy) {}

  /// [rt-safe] Sleep until the next release (absolute time, restarted on EINTR) and advance it.
  WaitResult wait_next() noexcept;
  /// [rt-safe] Like wait_next() but never sleeps: returns the release if it has passed.
  bool try_next(WaitResult& out) noexcept;
  /// [rt-safe] Drop every release at or before `now` (cyclictest's behaviour after a late
  /// wake-up: the next wait sleeps for a future release). Returns how many were dropped; they are
  /// added to overruns().
  std::uint64_t skip_passed(TimePoint now) noexcept;

  TimePoint next_release() const noexcept { return next_; }
  Duration period() const noexcept { return period_; }
  OverrunPolicy policy() const noexcept { return policy_; }
  std::uint64_t releases() const noexcept { return releases_; }
  std::uint64_t overruns() const noexcept { return overruns_; }  // releases found already passed
  void set_policy(OverrunPolicy p) noexcept { policy_ = p; }
  void set_period(Duration p) noexcept { period_ = p; }
  void set_next(TimePoint t) noexcept { next_ = t; }

 private:
  WaitResult advance(TimePoint now) noexcept;
  TimePoint next_{};
  Duration period_{};
  OverrunPolicy policy_ = OverrunPolicy::catch_up;
  std::uint64_t releases_ = 0;
  std::uint64_t overruns_ = 0;
};

/// [rt-safe] Sleep until absolute time t on CLOCK_MONOTONIC (restarted on EINTR).
void sleep_until(TimePoint t) noexcept;

}  // namespace reflex::rt
