// EventSource: what an event-released hard task waits on ("frame N ready"): a counter that moves on
// every event; wait(last, deadline) returns as soon as it differs from `last`, or at the absolute
// deadline (the task's watchdog). ShmEventSource adapts shared/event.hpp's cross-process ShmEvent
// (what capture signals); LocalEvent owns one, for threads of one process and for tests.
#pragma once

#include <cstdint>

#include "shared/clock.hpp"
#include "shared/event.hpp"

namespace reflex::exec {

enum class WaitStatus : std::uint8_t { signalled, timed_out };

struct EventWait {
  WaitStatus status = WaitStatus::timed_out;
  std::uint64_t seq = 0;  // counter seen (unchanged on timed_out)
};

class EventSource {
 public:
  virtual ~EventSource() = default;
  /// [rt-safe, blocking] Until the counter differs from `last` or until `deadline` (absolute,
  /// CLOCK_MONOTONIC epoch). Never allocates.
  virtual EventWait wait(std::uint64_t last, TimePoint deadline) noexcept = 0;
  /// [rt-safe] Current counter, without blocking.
  virtual std::uint64_t current() const noexcept = 0;
};

/// Borrows a ShmEvent (in a shm region mapped by the caller; it must outlive this adapter).
class ShmEventSource final : public EventSource {
 public:
  explicit ShmEventSource(ShmEvent& ev) noexcept : ev_(&ev) {}
  EventWait wait(std::uint64_t last, TimePoint deadline) noexcept override {
    // ShmEvent counts in 32 bits: compare in 32 bits, so wrap-around is harmless.
    const auto r = ev_->wait(static_cast<std::uint32_t>(last), deadline);
    return {r == reflex::WaitResult::changed ? WaitStatus::signalled : WaitStatus::timed_out, ev_->value()};
  }
  std::uint64_t current() const noexcept override { return ev_->value(); }

 private:
  ShmEvent* ev_;
};

/// Owns a ShmEvent in process memory.
class LocalEvent final : public EventSource {
 public:
  LocalEvent() noexcept : src_(ev_) { ev_.init(); }
  LocalEvent(const LocalEvent&) = delete;
  LocalEvent& operator=(const LocalEvent&) = delete;
  /// [rt-safe] Wake the waiting task(s).
  std::uint64_t signal() noexcept { return ev_.signal(); }
  EventWait wait(std::uint64_t last, TimePoint deadline) noexcept override { return src_.wait(last, deadline); }
  std::uint64_t current() const noexcept override { return src_.current(); }

 private:
  ShmEvent ev_;
  ShmEventSource src_;
};

}  // namespace reflex::exec
