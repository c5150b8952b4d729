// FramePool: one camera's frames in a shm region — N slots of metadata + pixel data, one writer
// (the capture process) and up to R registered readers (RT executive, soft trackers). Guarantees:
// a slot some reader is attached to is never rewritten; a reader never sees a slot being written;
// with N >= R + 2 the writer always finds a free slot (never waits); a dead reader's attachment is
// recorded (per slot, per reader) so the supervisor can reclaim it.
//
// Who owns what:
//   supervisor (or the capture process)  create() the region, unlink it, reclaim_dead_readers().
//   capture process (exactly one writer)  try_acquire() -> fill data() -> publish() (or abandon()).
//   readers (any process, R at most)     register_reader() once, then attach_newest() / detach()
//                                        per frame, unregister_reader() at exit.
//   anyone                               stats(), config().
//
// Protocol. Each slot has an atomic 64-bit state word: bit 63 = WRITING, bits 0..R-1 = "reader i
// is attached". A set of per-reader bits is used instead of a plain refcount (its popcount is the
// refcount) because it records *who* holds the slot in the same atomic step that takes it: a
// reader killed at any instant leaves either its bit set (reclaimable) or nothing, never a count
// that cannot be attributed. Writer: CAS state 0 -> WRITING (free, not newest), write, store the
// slot's sequence, store state 0 (release), then publish the slot as "newest" (release).
// Reader: load newest (acquire) -> CAS its bit in only if WRITING is clear -> re-check that the
// slot still holds the sequence it read from newest; otherwise clear its bit and retry.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shared/clock.hpp"
#include "shared/error.hpp"
#include "shared/event.hpp"
#include "shared/expected.hpp"
#include "shared/shm_region.hpp"

#ifndef REFLEX_MAX_READERS
#define REFLEX_MAX_READERS 16
#endif

namespace reflex {

inline constexpr std::string_view kFramePoolKind = "reflex.frame_pool";
inline constexpr std::uint32_t kFramePoolLayoutVersion = 2;
/// Readers are bits of the 64-bit slot state word (bit 63 is WRITING).
inline constexpr std::uint32_t kFramePoolMaxReaders = REFLEX_MAX_READERS;
static_assert(kFramePoolMaxReaders >= 1 && kFramePoolMaxReaders <= 63);
inline constexpr std::uint32_t kFramePoolMaxSlots = 256;

/// Geometry of a pool, fixed at create time.
struct FramePoolConfig {
  std::uint32_t slots = 0;         // N (>= 2; >= max_readers + 2 for a writer that never waits)
  std::uint32_t max_readers = 0;   // R (1..kFramePoolMaxReaders)
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;        // bytes per row
  std::uint32_t fourcc = 0;        // pixel format (V4L2 fourcc, same values as vision::PixelFormat)
  std::uint64_t frame_bytes = 0;   // bytes per slot's data; 0 = stride * height
};

/// Per-frame metadata, stored in the slot. The writer fills everything except `sequence`.
struct FrameInfo {
  std::uint64_t sequence = 0;         // pool sequence: 1, 2, 3, ... in publish order (set by publish)
  std::uint64_t source_sequence = 0;  // the source's own counter (V4L2 sequence)
  TimePoint capture_time{};           // when the camera captured it (V4L2: the driver's buffer stamp;
                                      // synthetic / recordings: the frame's paced release), reflex::Clock
  std::uint32_t bytes_used = 0;       // valid bytes in the slot's data
  std::uint32_t dropped_before = 0;   // frames the source lost just before this one
  TimePoint arrival_time{};           // when it was published in the pool ("frame N ready"; set by publish)
  std::uint8_t reserved[24]{};
};
static_assert(sizeof(FrameInfo) == 64);

// ---- shared layout (offsets from the payload start; no pointers) -------------------------------

struct alignas(64) FramePoolHeader {
  std::uint32_t slots;
  std::uint32_t max_readers;
  std::uint32_t width;
  std::uint32_t height;
  std::uint32_t stride;
  std::uint32_t fourcc;
  std::uint64_t frame_bytes;       // data capacity of one slot
  std::uint64_t slot_stride;       // bytes from one slot to the next (multiple of 64)
  std::uint64_t slots_offset;      // first slot, from the payload start
  std::uint64_t readers_offset;    // reader table, from the payload start
  std::atomic<std::uint32_t> initialised;  // 1 once create() laid everything out (release/acquire)
  std::uint32_t reserved0;
  // Written by the writer only.
  alignas(64) std::atomic<std::uint64_t> newest;  // (sequence << 16) | slot; 0 = nothing published
  std::atomic<std::uint64_t> published;           // frames published so far
  std::atomic<std::uint64_t> acquire_failures;    // try_acquire() calls that found no free slot
  std::atomic<std::int32_t> writer_pid;           // become_writer(): the writer's pid (0 = none)
  std::uint32_t reserved1;
  std::atomic<std::uint64_t> writer_starttime;
  std::uint8_t reserved2[64 - 40];
  // "a frame was published": signalled by publish(), waited on by wait_newer() / the dispatcher.
  alignas(64) ShmEvent frame_ready;
  std::uint8_t reserved3[64 - sizeof(ShmEvent)];
  std::uint8_t reserved4[64];
};
static_assert(sizeof(FramePoolHeader) == 256);
static_assert(offsetof(FramePoolHeader, newest) == 64);

struct alignas(64) FrameSlotHeader {
  std::atomic<std::uint64_t> state;     // bit 63 WRITING, bit i reader i attached
  std::atomic<std::uint64_t> sequence;  // pool sequence of the content (0 = never written)
  std::uint8_t reserved[48];
  FrameInfo info;                       // valid when sequence != 0, read only while attached
  // followed (at +128) by frame_bytes of data, 64-byte aligned
};
static_assert(sizeof(FrameSlotHeader) == 128);

struct alignas(64) FrameReaderEntry {
  std::atomic<std::int32_t> pid;          // 0 = free entry
  std::atomic<std::int32_t> attached;     // slot index, -1 = none (for people; the truth is the slot bits)
  std::atomic<std::uint64_t> starttime;   // /proc/<pid>/stat starttime, guards against pid reuse
  std::atomic<std::uint64_t> last_sequence;  // sequence of this reader's previous frame (0 = none)
  std::atomic<std::uint64_t> frames;      // frames attached so far
  std::atomic<std::uint64_t> skipped;     // frames skipped so far (published but never attached)
  std::uint8_t reserved[64 - 40];
};
static_assert(sizeof(FrameReaderEntry) == 64);
static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::int32_t>::is_always_lock_free);

// ---- API ---------------------------------------------------------------------------------------

/// Small error enum for the RT paths.
enum class PoolError : std::uint8_t {
  no_free_slot,      // try_acquire: every slot is attached, being written, or newest
  bad_slot,          // a slot index the caller does not hold
  nothing_published, // attach_newest: no frame yet
  no_new_frame,      // attach_newest: newest sequence < min_sequence
  contended,         // attach_newest: the writer recycled the slot under us too often; retry later
  bad_reader,        // reader id out of range or not registered
  already_attached,  // attach_newest while this reader still holds a frame (detach first)
  not_attached,      // detach without an attachment
  not_writer,        // writer call before become_writer()
};
const char* to_string(PoolError e) noexcept;

/// The writer's slot: its index and the bytes to fill.
struct WriteSlot {
  std::uint32_t index = 0;
  std::span<std::uint8_t> data;
};

/// What a reader gets while attached. Valid until detach(); the bytes are never rewritten before.
/// Build a vision::ImageView from data/bytes/width/height/stride/fourcc.
struct FrameRef {
  FrameInfo info;                   // copy of the slot's metadata
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;            // info.bytes_used
  std::uint32_t width = 0, height = 0, stride = 0, fourcc = 0;
  std::uint64_t sequence = 0;       // info.sequence
  std::uint64_t skipped = 0;        // frames published between this reader's previous frame and this one
  std::uint32_t slot = 0;
};

using ReaderId = std::uint32_t;

struct FramePoolStats {
  std::uint64_t published = 0;
  std::uint64_t acquire_failures = 0;
  std::uint64_t newest_sequence = 0;
  std::int32_t newest_slot = -1;
  pid_t writer_pid = 0;
  struct Slot {
    std::uint32_t refcount = 0;   // attached readers
    bool writing = false;
    std::uint64_t sequence = 0;
    std::uint64_t readers_mask = 0;
  };
  struct Reader {
    ReaderId id = 0;
    pid_t pid = 0;
    std::int32_t attached_slot = -1;
    std::uint64_t last_sequence = 0;
    std::uint64_t frames = 0;
    std::uint64_t skipped = 0;
  };
  std::vector<Slot> slots;
  std::vector<Reader> readers;  // registered entries only
  /// [non-rt] A table for people.
  std::string to_string() const;
};

class FramePool {
 public:
  /// [init-only] Bytes of region payload a pool of this geometry needs.
  static std::size_t payload_bytes(const FramePoolConfig& cfg) noexcept;

  /// [init-only] Create the pool's region (supervisor or capture process). Fails on a bad geometry
  /// (naming the field), or if a live region has that name (stale ones per opts.reclaim_stale).
  static Result<FramePool> create(std::string_view name, const FramePoolConfig& cfg,
                                  const shm::CreateOptions& opts = {});
  /// [init-only] Open an existing pool; its geometry is read from the region.
  static Result<FramePool> open(std::string_view name);
  /// [init-only] Open and require this geometry (frame_bytes 0 = stride * height); the error names
  /// each field that differs with both values.
  static Result<FramePool> open(std::string_view name, const FramePoolConfig& expect);

  FramePool(FramePool&&) noexcept = default;
  FramePool& operator=(FramePool&&) noexcept = default;
  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;
  ~FramePool() = default;

  const FramePoolConfig& config() const noexcept { return cfg_; }
  const shm::Region& region() const noexcept { return region_; }

  // ---- writer (one process, one thread) ----
  /// [init-only] Make this handle the pool's one writer (records pid + starttime in the header).
  /// Fails, naming the pid, if another live process is the writer; a dead writer is replaced
  /// (the slots it held while writing are freed).
  Result<void> become_writer();
  /// [rt-safe] Take a free slot for writing. Never waits: with N >= R + 2 it always succeeds;
  /// otherwise no_free_slot (counted in stats().acquire_failures). Never hands out the newest slot.
  Expected<WriteSlot, PoolError> try_acquire() noexcept;
  /// [rt-safe] The data of a slot the writer holds.
  std::span<std::uint8_t> data(std::uint32_t slot) noexcept;
  /// [rt-safe] Publish a slot the writer holds as the newest frame; returns its pool sequence.
  /// `info.sequence` is ignored (the pool numbers frames 1, 2, 3...). bytes_used is clamped.
  Expected<std::uint64_t, PoolError> publish(std::uint32_t slot, const FrameInfo& info) noexcept;
  /// [rt-safe] Give a held slot back without publishing (e.g. the capture failed).
  Expected<void, PoolError> abandon(std::uint32_t slot) noexcept;

  // ---- readers ----
  /// [init-only] Take an entry of the reader table for this process; fails clearly when all R
  /// entries are taken (naming R and the pids that hold them).
  Result<ReaderId> register_reader();
  /// [rt-safe] Attach reader `id` to the newest frame with sequence >= min_sequence. Lock-free:
  /// retries only when the writer recycled the slot between the load of "newest" and the attach
  /// (bounded; `contended` after many). One attachment per reader at a time.
  Expected<FrameRef, PoolError> attach_newest(ReaderId id, std::uint64_t min_sequence = 0) noexcept;
  /// [rt-safe] Release reader `id`'s attachment.
  Expected<void, PoolError> detach(ReaderId id) noexcept;
  /// [init-only] Detach if attached and free the entry.
  Expected<void, PoolError> unregister_reader(ReaderId id) noexcept;

  // ---- supervisor ----
  /// [non-rt] Release the attachments and free the entries of readers whose process is gone (or
  /// whose pid was reused: starttime differs). Returns how many readers were reclaimed.
  std::size_t reclaim_dead_readers();
  /// [non-rt] A consistent-enough snapshot for people (each word read atomically).
  FramePoolStats stats() const;

  /// [rt-safe, blocking] Sleep until a frame with sequence > than_sequence is published or the
  /// deadline (reflex::Clock) passes. Does not attach.
  WaitResult wait_newer(std::uint64_t than_sequence, TimePoint deadline) noexcept;
  /// [rt-safe] The pool's "frame published" event (publish() signals it), for dispatchers that
  /// wait on several things.
  ShmEvent& frame_event() noexcept { return hdr_->frame_ready; }

  /// [rt-safe] Sequence of the newest published frame (0 = none).
  std::uint64_t newest_sequence() const noexcept {
    return hdr_->newest.load(std::memory_order_acquire) >> kSlotBits;
  }

 private:
  static constexpr unsigned kSlotBits = 16;
  static constexpr std::uint64_t kWriting = 1ull << 63;

  FramePool(shm::Region region, const FramePoolConfig& cfg) noexcept;
  FrameSlotHeader& slot(std::uint32_t i) const noexcept {
    return *reinterpret_cast<FrameSlotHeader*>(base_ + hdr_->slots_offset + hdr_->slot_stride * i);
  }
  std::uint8_t* slot_data(std::uint32_t i) const noexcept {
    return base_ + hdr_->slots_offset + hdr_->slot_stride * i + sizeof(FrameSlotHeader);
  }
  FrameReaderEntry& reader(ReaderId i) const noexcept {
    return reinterpret_cast<FrameReaderEntry*>(base_ + hdr_->readers_offset)[i];
  }
  void release_reader_bit(ReaderId id) noexcept;

  shm::Region region_;
  FramePoolConfig cfg_;
  std::uint8_t* base_ = nullptr;
  FramePoolHeader* hdr_ = nullptr;
  std::uint32_t cursor_ = 0;  // writer: where try_acquire starts looking (process-local)
  bool writer_ = false;       // become_writer() succeeded on this handle
};

}  // namespace reflex
