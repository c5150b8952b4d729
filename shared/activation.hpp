// One activation of any vision process — a hard task of the RT executive, a soft tracker, a
// monolithic loop — as ONE record: release, start, end, absolute deadline, the frame it used
// (the camera's own capture stamp and the frame's arrival in the pool) and the vision payload.
// ActivationLog is where a process records them: running statistics in a latest-value cell
// (any reader, never blocking the writer) and the records in a trace ring drained by ONE
// collector. record() is the one place that counts misses, overruns and intervals.
// Layout in shared memory, offsets only; versioned with the region that holds it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "shared/clock.hpp"
#include "shared/latest_cell.hpp"
#include "shared/spsc_ring.hpp"
#include "shared/stats.hpp"

namespace reflex {

/// How an activation was released.
enum class ActivationKind : std::uint8_t {
  periodic = 0,    // an absolute-time timer
  event = 1,       // an event (a frame arrived)
  watchdog = 2,    // no event in time: released by the watchdog
  dispatched = 3,  // pushed by the dispatcher (soft processes)
};

enum ActivationFlags : std::uint16_t {
  kActNone = 0,
  kActWatchdog = 1u << 0,      // released by the watchdog (no frame arrived in time)
  kActNoFrame = 1u << 1,       // no frame could be attached
  kActCoalesced = 1u << 2,     // pending activations were folded into this one
  kActOverrun = 1u << 3,       // releases before this one were missed / dropped while busy
  kActMonolithic = 1u << 4,    // an iteration of a monolithic Frontvision / Omnivision loop
  kActDeadlineMiss = 1u << 5,  // ended after its deadline (set by ActivationLog::record)
  kActIdle = 1u << 6,          // nothing was due (a watchdog wake-up while the camera is not streaming):
                               // counted as idle only — no activation, no miss, not traced
  kActRtdbError = 1u << 7,     // its result could not be written into the RTDB
  kActHeld = 1u << 8,          // released late: it was due while a predecessor had not finished
  kActTimingChanged = 1u << 9, // its period / phase / deadline changed at this release (on line)
  kActNoProcess = 1u << 10,    // an external process: none was attached to activate
};

/// What the vision work of an activation produced (the pipeline's payload of the record).
struct VisionPayload {
  std::uint32_t pixels = 0;     // work done: pixels visited
  std::uint8_t found = 0;       // the tracked object was found (hard tasks: the scan ran)
  std::uint8_t reserved0[3]{};
  float nearest_m = -1.f;       // hard tasks: nearest obstacle (m), -1 none / not metric
  std::uint32_t reserved1 = 0;
};
static_assert(sizeof(VisionPayload) == 16);

/// One activation. Times on reflex::Clock (one clock for every process of the machine).
struct ActivationRecord {
  TimePoint release{};          // hard: the frame's arrival; soft: the dispatcher's push; periodic: the timer's release
  TimePoint start{};            // the body was entered
  TimePoint end{};              // results written
  TimePoint deadline{};         // absolute (release + relative deadline); {} = none
  TimePoint frame_capture{};    // the camera's own stamp of the frame used (V4L2: the driver's)
  TimePoint frame_arrival{};    // when that frame was published in the pool
  std::uint64_t index = 0;      // activation number of this process: 0, 1, 2, ...
  std::uint64_t frame_seq = 0;  // source sequence of the frame used (executive tasks: the body's user value)
  std::uint64_t event_seq = 0;  // the event count that released it (event tasks)
  std::uint32_t frames_skipped = 0;       // frames of its camera it did not see beyond its period
  std::uint32_t skipped_activations = 0;  // its releases missed, dropped or folded since the previous one
  std::uint16_t process = 0;    // index of the process (task) in its table
  std::uint16_t flags = 0;      // ActivationFlags
  std::uint8_t kind = 0;        // ActivationKind
  std::uint8_t reserved0[3]{};
  VisionPayload payload{};
  std::uint8_t reserved1[24]{};
};
static_assert(std::is_trivially_copyable_v<ActivationRecord>);
static_assert(sizeof(ActivationRecord) == 128);

/// Running statistics of a process's activations (published after every record()).
struct ActivationStats {
  std::uint64_t activations = 0;
  std::uint64_t deadline_misses = 0;   // end > deadline
  std::uint64_t overruns = 0;          // records flagged kActOverrun
  std::uint64_t watchdog = 0;          // released by the watchdog
  std::uint64_t no_frame = 0;          // found no frame to attach
  std::uint64_t coalesced = 0;         // pending activations folded into newer ones
  std::uint64_t skipped_frames = 0;    // sum of frames_skipped
  std::uint64_t skipped_activations = 0;  // sum of skipped_activations
  std::uint64_t found = 0;             // activations whose object was found
  std::uint64_t trace_dropped = 0;     // records lost: the trace ring was full (collector too slow)
  std::uint64_t idle = 0;              // wake-ups with nothing due (kActIdle): not activations
  std::uint64_t rtdb_errors = 0;       // activations whose RTDB write failed (kActRtdbError)
  std::uint64_t last_frame = 0;
  OnlineStats response;                // end - release
  OnlineStats latency;                 // start - release
  OnlineStats execution;               // end - start
  OnlineStats interval;                // start(k) - start(k-1)
  TimePoint last_start{};
  TimePoint last_end{};
  Duration last_response{};
};
static_assert(std::is_trivially_copyable_v<ActivationStats>);

/// A process's activation log in shared memory: a LatestCell<ActivationStats> then a
/// SpscRing<ActivationRecord>. One writer (the process that runs the activations), any number of
/// stats readers, ONE trace consumer (the collector).
class ActivationLog {
 public:
  static constexpr std::size_t cell_bytes() noexcept { return (LatestCell<ActivationStats>::bytes() + 63) / 64 * 64; }
  /// Bytes for a log with a ring of `capacity` records (a power of two).
  static constexpr std::size_t bytes_for(std::size_t capacity) noexcept {
    return cell_bytes() + (SpscRing<ActivationRecord>::bytes_for(capacity) + 63) / 64 * 64;
  }
  /// [init-only] Initialise a log in `mem` (64-byte aligned). Before anyone attaches.
  static Expected<ActivationLog, RingError> create(void* mem, std::size_t bytes, std::size_t capacity) noexcept {
    if (bytes < cell_bytes()) return unexpected(RingError::too_small);
    auto* base = static_cast<std::byte*>(mem);
    auto cell = LatestCell<ActivationStats>::create(base);
    cell.write(ActivationStats{});
    auto ring = SpscRing<ActivationRecord>::create(base + cell_bytes(), bytes - cell_bytes(), capacity);
    if (!ring) return unexpected(ring.error());
    return ActivationLog(cell, *ring);
  }
  /// [init-only] Attach to a log made by create() (possibly in another process) to read its
  /// stats or collect its records. Sizes read from the memory are checked.
  static Expected<ActivationLog, RingError> attach(void* mem, std::size_t bytes) noexcept {
    if (bytes < cell_bytes() || reinterpret_cast<std::uintptr_t>(mem) % 64 != 0) return unexpected(RingError::too_small);
    auto* base = static_cast<std::byte*>(mem);
    if (!LatestCell<ActivationStats>::fits(base)) return unexpected(RingError::elem_size_mismatch);
    auto ring = SpscRing<ActivationRecord>::attach(base + cell_bytes(), bytes - cell_bytes());
    if (!ring) return unexpected(ring.error());
    return ActivationLog(LatestCell<ActivationStats>::attach(base), *ring);
  }
  /// [init-only] Attach as the log's (new) writer: a predecessor killed mid-write is repaired and
  /// the counters continue from the published ones (a restarted process keeps its history).
  static Expected<ActivationLog, RingError> take_over(void* mem, std::size_t bytes) noexcept {
    auto log = attach(mem, bytes);
    if (!log) return log;
    log->cell_.repair();
    log->stats_ = log->cell_.read();
    return log;
  }

  /// [rt-safe] Writer only. Count the activation, flag a deadline miss, publish the stats and
  /// push the record (a full ring counts trace_dropped and never blocks). No allocation, no lock.
  void record(ActivationRecord r) noexcept {
    auto& s = stats_;
    if (r.deadline != TimePoint{} && r.end > r.deadline) r.flags = static_cast<std::uint16_t>(r.flags | kActDeadlineMiss);
    if (r.flags & kActIdle) {
      ++s.idle;
      cell_.write(s);
      return;
    }
    if (s.activations > 0 && s.last_start != TimePoint{}) s.interval.add(r.start - s.last_start);
    ++s.activations;
    s.deadline_misses += (r.flags & kActDeadlineMiss) != 0;
    s.overruns += (r.flags & kActOverrun) != 0;
    s.watchdog += (r.flags & kActWatchdog) != 0;
    s.no_frame += (r.flags & kActNoFrame) != 0;
    s.found += r.payload.found != 0;
    s.rtdb_errors += (r.flags & kActRtdbError) != 0;
    s.skipped_frames += r.frames_skipped;
    s.skipped_activations += r.skipped_activations;
    if (r.flags & kActCoalesced) s.coalesced += r.skipped_activations;
    if (!(r.flags & (kActNoFrame | kActWatchdog))) s.last_frame = r.frame_seq;
    s.response.add(r.end - r.release);
    s.latency.add(r.start - r.release);
    s.execution.add(r.end - r.start);
    s.last_start = r.start;
    s.last_end = r.end;
    s.last_response = r.end - r.release;
    if (!ring_.try_push(r)) ++s.trace_dropped;
    cell_.write(s);
  }
  /// [rt-safe] Writer only: the stats as the writer holds them.
  const ActivationStats& own_stats() const noexcept { return stats_; }
  /// [rt-safe] Any process: the latest published stats (a consistent copy). Bounded: false when
  /// no consistent copy was had in `attempts` tries (a writer stuck mid-write, i.e. killed or
  /// stopped in it) — never spins for ever on a dead writer.
  bool read_stats(ActivationStats& out, int attempts = 1000) const noexcept {
    for (int i = 0; i < attempts; ++i)
      if (cell_.try_read(out)) return true;
    return false;
  }
  /// [rt-safe] The ONE collector: next record, false if none.
  bool try_pop(ActivationRecord& out) noexcept { return ring_.try_pop(out); }

 private:
  ActivationLog(LatestCell<ActivationStats> cell, SpscRing<ActivationRecord> ring) noexcept
      : cell_(cell), ring_(ring) {}
  LatestCell<ActivationStats> cell_;
  SpscRing<ActivationRecord> ring_;
  ActivationStats stats_{};  // the writer's working copy
};

}  // namespace reflex
