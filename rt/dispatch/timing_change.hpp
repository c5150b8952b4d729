// On-line changes of a process's period, phase and deadline (CAMBADA PMAN's PMAN_msgupd): applied
// at once, or held as a pending change that the dispatcher applies at the process's next activation
// under its current timing — that activation happens, with the new deadline, and the following
// ones follow the new period and phase (release_rule.hpp). Plain data (it lives in shared memory as
// well as in a dispatcher's table) and [rt-safe] functions; whoever owns the record serialises
// access to it.
#pragma once

#include <cstdint>

#include "rt/dispatch/release_rule.hpp"

namespace reflex::dispatch {

/// A process's timing in the dispatcher's units: period and phase in ticks, deadline as the
/// dispatcher defines it (PMAN: microseconds after the release).
struct Timing {
  std::uint32_t period = 1;
  std::uint32_t phase = 0;
  std::uint32_t deadline = 0;
};

/// Which fields a change sets.
enum TimingField : std::uint8_t { kTimingPeriod = 1, kTimingPhase = 2, kTimingDeadline = 4 };

struct TimingChange {
  std::uint8_t fields = 0;  // TimingField bits
  Timing value;
};

enum class TimingChangeError : std::uint8_t { none, no_field, bad_period, bad_deadline };

/// [rt-safe] Can `c` be applied? (a period of at least 1, a deadline of at least 1, some field)
constexpr TimingChangeError check(const TimingChange& c) noexcept {
  if ((c.fields & (kTimingPeriod | kTimingPhase | kTimingDeadline)) == 0) return TimingChangeError::no_field;
  if ((c.fields & kTimingPeriod) && c.value.period < 1) return TimingChangeError::bad_period;
  if ((c.fields & kTimingDeadline) && c.value.deadline < 1) return TimingChangeError::bad_deadline;
  return TimingChangeError::none;
}

/// [rt-safe] Apply a checked change; returns the fields that actually changed value.
constexpr std::uint8_t apply(Timing& t, const TimingChange& c) noexcept {
  std::uint8_t changed = 0;
  if ((c.fields & kTimingPeriod) && t.period != c.value.period) {
    t.period = c.value.period;
    changed |= kTimingPeriod;
  }
  if ((c.fields & kTimingPhase) && t.phase != c.value.phase) {
    t.phase = c.value.phase;
    changed |= kTimingPhase;
  }
  if ((c.fields & kTimingDeadline) && t.deadline != c.value.deadline) {
    t.deadline = c.value.deadline;
    changed |= kTimingDeadline;
  }
  return changed;
}

/// A change waiting for the next activation. A second change before then merges into it (its
/// fields win).
struct PendingTiming {
  std::uint8_t armed = 0;
  TimingChange change;

  /// [rt-safe] Hold `c` (checked) for the next activation.
  constexpr void hold(const TimingChange& c) noexcept {
    if (!armed) change = TimingChange{};
    if (c.fields & kTimingPeriod) change.value.period = c.value.period;
    if (c.fields & kTimingPhase) change.value.phase = c.value.phase;
    if (c.fields & kTimingDeadline) change.value.deadline = c.value.deadline;
    change.fields = static_cast<std::uint8_t>(change.fields | c.fields);
    armed = 1;
  }
};

/// What activate() did on one tick.
struct Activation {
  bool released = false;       // the process is due on this tick
  bool applied_change = false; // a pending change took effect at this activation
};

/// [rt-safe] The dispatcher's step for one process on `tick`: due under its current timing (the one
/// release rule); if due and a change is pending, apply it now.
constexpr Activation activate(std::uint64_t tick, Timing& t, PendingTiming& p) noexcept {
  Activation a;
  a.released = is_released(tick, t.period, t.phase);
  if (a.released && p.armed) {
    apply(t, p.change);
    p.armed = 0;
    a.applied_change = true;
  }
  return a;
}

}  // namespace reflex::dispatch
