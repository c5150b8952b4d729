// Shared-memory layout of a running vision pipeline ("reflex.pipeline" v1, region
// "<instance>.pipeline"): a header with the run's control words, one block per camera and one per
// runtime process, then per process an activation ring (dispatcher -> soft process) and a trace
// ring (process -> supervisor). Offsets from the payload start, never pointers; static_asserted.
//
// Who writes what:
//   supervisor   creates the region and every static field; stop; restarts; reads everything.
//   capture      CameraBlock counters of its camera.
//   dispatcher   (a thread of the RT executive, one per camera) ProcessBlock::pushed_seq,
//                released, skipped_activations of that camera's soft processes; produces into
//                their activation rings and signals their wake event.
//   soft process its ProcessBlock's done_seq, busy and counters; consumes its activation ring;
//                produces into its trace ring.
//   supervisor   the ONE consumer of every trace ring.
// A soft process is busy while pushed_seq > done_seq: the dispatcher uses that to apply the
// overload policy without a lock, and a restarted process catches done_seq up to pushed_seq.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "linux_side/report/trace.hpp"
#include "shared/clock.hpp"
#include "shared/event.hpp"
#include "shared/spsc_ring.hpp"

namespace reflex::pipeline {

inline constexpr char kPipelineKind[] = "reflex.pipeline";
inline constexpr std::uint32_t kPipelineLayoutVersion = 1;
inline constexpr std::size_t kActivationRingCapacity = 8;
inline constexpr std::size_t kMaxRuntimeProcesses = 16;
inline constexpr std::size_t kMaxRuntimeCameras = 4;

/// One release of a soft process by the dispatcher.
struct ActivationRecord {
  TimePoint release{};            // when the dispatcher pushed it
  std::uint64_t seq = 0;          // this process's activation number (1, 2, ...) = pushed_seq after the push
  std::uint64_t frame = 0;        // camera frame number that released it (source sequence)
  std::uint32_t skipped_before = 0;  // releases skipped (busy) just before this one
  std::uint32_t reserved = 0;
};
static_assert(sizeof(ActivationRecord) == 32);
static_assert(std::is_trivially_copyable_v<ActivationRecord>);

enum class RuntimeKind : std::uint8_t { hard = 0, soft = 1, monolithic = 2 };

struct alignas(64) CameraBlock {
  char name[16];
  Duration period;
  std::int32_t capture_pid;
  std::uint32_t reserved0;
  std::uint8_t reserved1[32];
  // Written by the capture process.
  alignas(64) std::atomic<std::uint64_t> frames;       // frames published
  std::atomic<std::uint64_t> source_errors;            // frames the source failed to deliver
  std::atomic<std::uint64_t> acquire_failures;         // no free pool slot (must stay 0)
  std::atomic<std::uint64_t> last_frame;               // source sequence of the newest frame
  std::atomic<std::uint32_t> finished;                 // 1: the source ended / frame budget reached
  std::atomic<std::uint32_t> state;                    // REFLEX_CAMSTATE_* (reflex_items.h)
  std::atomic<std::uint64_t> dropped;                  // frames the source lost (V4L2 sequence gaps)
  std::atomic<std::uint64_t> lost;                     // times the camera was lost (unplugged) mid-stream
  std::uint8_t reserved2[64 - 56];
};
static_assert(sizeof(CameraBlock) == 128);
static_assert(offsetof(CameraBlock, state) == 100 && offsetof(CameraBlock, lost) == 112);

struct alignas(64) ProcessBlock {
  // Static, written by the supervisor before any child starts.
  char name[16];
  char tracker[32];
  std::int32_t camera;            // index into the camera blocks
  std::int32_t priority;
  Duration period;
  Duration offset;
  std::uint8_t kind;              // RuntimeKind
  std::uint8_t reserved0[7];
  std::uint64_t activation_ring_offset;  // SpscRing<ActivationRecord> (soft only; 0 = none)
  std::uint64_t trace_ring_offset;       // SpscRing<report::TraceRecord>
  std::uint64_t trace_ring_bytes;
  std::uint8_t reserved1[128 - 104];
  // Supervisor.
  alignas(64) std::atomic<std::int32_t> pid;           // current process (0: none)
  std::atomic<std::uint32_t> restarts;
  std::atomic<std::uint32_t> ready;                    // the process finished its init
  std::uint8_t reserved2[64 - 12];
  // Dispatcher (one producer per soft process: its camera's executive thread).
  alignas(64) std::atomic<std::uint64_t> pushed_seq;   // activations pushed so far
  std::atomic<std::uint64_t> released;                 // times the dispatcher released it
  std::atomic<std::uint64_t> skipped_activations;      // releases dropped: busy (skip) or ring full
  std::uint8_t reserved3[64 - 24];
  // The process itself.
  alignas(64) std::atomic<std::uint64_t> done_seq;     // seq of the last activation it completed
  std::atomic<std::uint64_t> activations;              // activations run
  std::atomic<std::uint64_t> coalesced;                // pending activations folded into a newer one
  std::atomic<std::uint64_t> skipped_frames;
  std::atomic<std::uint64_t> deadline_misses;
  std::atomic<std::uint64_t> no_frame;                 // activations that found no frame
  std::atomic<std::uint64_t> watchdog;                 // hard: watchdog releases (no frame in time)
  std::atomic<std::uint64_t> trace_dropped;            // trace ring full (supervisor too slow)
  std::atomic<std::int64_t> last_start_ns;
  std::atomic<std::int64_t> max_interval_ns;
  std::atomic<std::int64_t> last_response_ns;
  std::atomic<std::uint64_t> last_frame;
  std::atomic<std::uint32_t> busy;                     // inside an activation (for people)
  std::uint32_t reserved4;
  std::uint8_t reserved5[128 - 104];
  // Wake-up of a soft process (dispatcher signals after a push; stop signals too).
  alignas(64) ShmEvent wake;
  std::uint8_t reserved6[64 - sizeof(ShmEvent)];
};
static_assert(sizeof(ProcessBlock) == 128 + 64 + 64 + 128 + 64);
static_assert(offsetof(ProcessBlock, pid) == 128);

struct alignas(64) PipelineHeader {
  std::uint32_t camera_count;
  std::uint32_t process_count;
  std::int32_t supervisor_pid;
  std::uint8_t architecture;      // Architecture
  std::uint8_t reserved0[3];
  TimePoint start_time;           // capture processes release frame 0 at start_time (cameras in phase)
  std::atomic<std::uint32_t> stop;     // 1: every process finishes its current work and exits
  std::atomic<std::uint32_t> go;       // 1: start_time is set, capture may start
  std::uint64_t frame_budget;     // capture stops after this many frames (0: unlimited)
  std::uint8_t reserved1[64 - 40];
  CameraBlock cameras[kMaxRuntimeCameras];
  ProcessBlock processes[kMaxRuntimeProcesses];
};
static_assert(offsetof(PipelineHeader, cameras) == 64);

constexpr std::size_t align64(std::size_t n) noexcept { return (n + 63) / 64 * 64; }
constexpr std::size_t activation_ring_bytes() noexcept {
  return align64(SpscRing<ActivationRecord>::bytes_for(kActivationRingCapacity));
}
constexpr std::size_t trace_ring_bytes(std::size_t cap) noexcept {
  return align64(SpscRing<report::TraceRecord>::bytes_for(cap));
}
constexpr std::size_t pipeline_payload_bytes(std::size_t processes, std::size_t trace_cap) noexcept {
  return align64(sizeof(PipelineHeader)) + processes * (activation_ring_bytes() + trace_ring_bytes(trace_cap));
}

}  // namespace reflex::pipeline
