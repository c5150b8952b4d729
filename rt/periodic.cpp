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
  next_ += period_;
  return r;
}

WaitResult PeriodicTimer::wait_next() noexcept {
  TimePoint now = Clock::now();
  if (now < next_) {
    sleep_until(next_);
    now = Clock::now();
    // woke on time (now >= next_ - clock conversion noise): not an overrun
    WaitResult r;
    r.release = next_;
    ++releases_;
    next_ += period_;
    return r;
  }
  return advance(now);
}

bool PeriodicTimer::try_next(WaitResult& out) noexcept {
  const TimePoint now = Clock::now();
  if (now < next_) return false;
  out = advance(now);
  return true;
}

}  // namespace reflex::rt
