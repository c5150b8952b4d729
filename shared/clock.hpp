// reflex::Clock — the one clock of reflex: the invariant TSC scaled to nanoseconds where the CPU
// has one (cpuid: constant_tsc + nonstop_tsc), CLOCK_MONOTONIC otherwise. All reflex processes on
// a machine share one calibration (kept in shm), so stamps taken in different processes compare;
// Clock::resync() keeps it steered onto CLOCK_MONOTONIC.
// Time is typed: Clock::time_point and std::chrono durations; raw TSC counts only as Tsc::Ticks.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace reflex {

enum class ClockSource : std::uint32_t { tsc = 1, monotonic = 2 };

struct ClockCalibration {
  ClockSource source = ClockSource::monotonic;
  std::uint32_t shift = 0;
  std::uint64_t mult = 0;            // ns = ((ticks - tsc_anchor) * mult) >> shift + mono_anchor_ns
  std::uint64_t tsc_anchor = 0;
  std::int64_t mono_anchor_ns = 0;
  double tsc_hz = 0;                 // for people and for RTAI's nano2count
};

struct Clock {
  using rep = std::int64_t;
  using period = std::nano;
  using duration = std::chrono::nanoseconds;
  using time_point = std::chrono::time_point<Clock>;
  static constexpr bool is_steady = true;

  /// [rt-safe after init] Now, in the CLOCK_MONOTONIC epoch.
  static time_point now() noexcept;
  /// [init-only] Calibrate (or load the machine's shared calibration). Idempotent; now() calls it
  /// lazily, so call it during init to keep the first now() cheap. REFLEX_CLOCK=monotonic forces
  /// the fallback, REFLEX_CLOCK=tsc refuses to start without an invariant TSC.
  static void init();
  /// [non-rt] Steer the machine's shared conversion back onto CLOCK_MONOTONIC: the kernel slews
  /// MONOTONIC by ppm, so a fixed TSC rate drifts by microseconds a minute. Measures the offset,
  /// re-estimates the rate over the longest baseline (first calibration -> now) and removes the
  /// offset over the next second, continuously (no step). Try-locked and rate-limited (5 Hz), so
  /// any long-running non-RT loop may call it; init() calls it too. RT readers are never blocked.
  static void resync();
  /// [rt-safe] now() - CLOCK_MONOTONIC; small (microseconds) while someone resyncs.
  static duration offset_from_monotonic() noexcept;
  static const ClockCalibration& calibration() noexcept;
  static ClockSource source() noexcept { return calibration().source; }
  static std::string describe();  // [non-rt] e.g. "tsc 2.10 GHz (invariant)"

  /// [rt-safe] Conversion between CLOCK_MONOTONIC timespec-style nanoseconds and Clock.
  static time_point from_monotonic_ns(std::int64_t ns) noexcept { return time_point(duration(ns)); }
};

using Duration = Clock::duration;
using TimePoint = Clock::time_point;

/// Raw TSC access, for RTAI "counts" and for cheap intra-thread deltas.
struct Tsc {
  struct Ticks {
    std::uint64_t count = 0;
    friend constexpr bool operator==(Ticks, Ticks) = default;
    friend constexpr auto operator<=>(Ticks, Ticks) = default;
  };
  /// [rt-safe] rdtsc (not serialising; fine for timestamps, not for instruction-level timing).
  static Ticks read() noexcept;
  /// [non-rt] cpuid says constant_tsc + nonstop_tsc (invariant TSC, CPUID 0x80000007 EDX bit 8).
  static bool invariant() noexcept;
  /// [rt-safe after init] Conversions with the shared calibration (monotonic source: 1 tick = 1 ns).
  static Duration to_duration(std::uint64_t ticks) noexcept;
  static std::uint64_t from_duration(Duration d) noexcept;
  static TimePoint to_time(Ticks t) noexcept;
};

/// [rt-safe] A duration in (fractional) milliseconds or microseconds, for printing only.
inline double to_ms(Duration d) noexcept { return std::chrono::duration<double, std::milli>(d).count(); }
inline double to_us(Duration d) noexcept { return std::chrono::duration<double, std::micro>(d).count(); }

/// [rt-safe] CLOCK_MONOTONIC read through the vDSO, typed.
TimePoint monotonic_now() noexcept;

}  // namespace reflex
