// PeriodicTimer implementation.
#include "rt/periodic.hpp"

#include <time.h>

#include <cerrno>

namespace reflex::rt {

void sleep_until(TimePoint t) noexcept {
  const auto ns = t.time_since_epoch().count();
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

WaitResult PeriodicTimer::advance(TimePoint now) noexcept {
  // Precondition: now >= next_, i.e. the release had already passed when the wait began.
  WaitResult r;
  const auto n = 1 + static_cast<std::uint64_t>((now - next_) / period_);  // releases at or before now
  r.missed = n;
  ++releases_;
  ++overruns_;
  if (policy_ == OverrunPolicy::skip) {
    next_ += period_ * static_cast<std::int64_t>(n - 1);  // run once, for the newest passed release
  }
  r.release = next_;
  r.woke = now;
  next_ += period_;
  return r;
}

std::uint64_t PeriodicTimer::skip_passed(TimePoint now) noexcept {
  if (now < next_) return 0;
  const auto n = 1 + static_cast<std::uint64_t>((now - next_) / period_);
  next_ += period_ * static_cast<std::int64_t>(n);
  overruns_ += n;
  return n;
}

WaitResult PeriodicTimer::wait_next() noexcept {
  // CLOCK_MONOTONIC (vDSO) rather than the TSC-scaled Clock::now(): the sleep is on
  // CLOCK_MONOTONIC, so the lateness is measured on the clock the kernel woke us by.
  TimePoint now = monotonic_now();
  if (now < next_) {
    sleep_until(next_);
    // woke on time (the sleep only returns at or after next_): not an overrun
    WaitResult r;
    r.woke = monotonic_now();
    r.release = next_;
    ++releases_;
    next_ += period_;
    return r;
  }
  return advance(now);
}

bool PeriodicTimer::try_next(WaitResult& out) noexcept {
  const TimePoint now = monotonic_now();
  if (now < next_) return false;
  out = advance(now);
  return true;
}

}  // namespace reflex::rt
