// Shared-memory layout of a running vision pipeline ("reflex.pipeline" v3, region
// "<instance>.pipeline"): a header with the run's control words, one block per camera and one per
// runtime process, then per process its release ring (soft processes: dispatcher -> process)
// and its ActivationLog (the process's stats and trace ring, shared/activation.hpp). Offsets from
// the payload start, never pointers; static_asserted; every offset is checked when opened.
//
// Who writes what:
//   supervisor   creates the region and every static field; stop; restarts; pid, ready; the
//                processes' TimingMailbox (on-line timing changes the dispatcher takes).
//   capture      its camera's CameraBlock counters.
//   dispatcher   (in the RT executive, one per camera) the DispatchSlot producer line of that
//                camera's soft processes and their release rings; signals their wake events.
//   process      its DispatchSlot::done_seq and `busy`; the ONLY writer of its ActivationLog
//                (hard tasks: the executive records them here).
//   supervisor   the ONE collector of every ActivationLog's trace ring.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "shared/activation.hpp"
#include "shared/clock.hpp"
#include "shared/dispatch_slot.hpp"
#include "shared/layout.hpp"
#include "shared/spsc_ring.hpp"

namespace reflex::pipeline {

inline constexpr char kPipelineKind[] = "reflex.pipeline";
inline constexpr std::uint32_t kPipelineLayoutVersion = 3;  // 3: TimingMailbox, Release flags/period/deadline
inline constexpr std::size_t kReleaseRingCapacity = 8;
inline constexpr std::size_t kMaxRuntimeProcesses = 16;
inline constexpr std::size_t kMaxRuntimeCameras = 4;
inline constexpr std::size_t kMaxChildren = 32;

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
  std::uint64_t release_ring_offset;  // SpscRing<Release> (soft only; 0 = none)
  std::uint64_t log_offset;           // ActivationLog
  std::uint64_t log_bytes;
  std::uint8_t reserved1[128 - 104];
  // Supervisor.
  alignas(64) std::atomic<std::int32_t> pid;           // current process (0: none)
  std::atomic<std::uint32_t> restarts;
  std::atomic<std::uint32_t> ready;                    // the process finished its init
  std::atomic<std::uint32_t> busy;                     // the process is inside an activation (for people)
  TimingMailbox timing;                                // on-line timing changes for the dispatcher
  std::uint8_t reserved2[64 - 16 - sizeof(TimingMailbox)];
  // Dispatcher and process (soft processes).
  DispatchSlot dispatch;
};
static_assert(sizeof(ProcessBlock) == 128 + 64 + sizeof(DispatchSlot));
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
  std::uint64_t log_capacity;     // records per ActivationLog trace ring
  std::uint8_t reserved1[64 - 48];
  CameraBlock cameras[kMaxRuntimeCameras];
  ProcessBlock processes[kMaxRuntimeProcesses];
  // Every child the supervisor started (0: none), so that the next start can find the ones a
  // killed supervisor left behind.
  alignas(64) std::atomic<std::int32_t> children[kMaxChildren];
};
static_assert(offsetof(PipelineHeader, cameras) == 64);

constexpr std::size_t release_ring_bytes() noexcept {
  return align64(SpscRing<Release>::bytes_for(kReleaseRingCapacity));
}
/// Payload of a pipeline region with `processes` processes and logs of `log_capacity` records.
constexpr std::size_t pipeline_payload_bytes(std::size_t processes, std::size_t log_capacity) noexcept {
  return align64(sizeof(PipelineHeader)) + processes * (release_ring_bytes() + ActivationLog::bytes_for(log_capacity));
}

}  // namespace reflex::pipeline
