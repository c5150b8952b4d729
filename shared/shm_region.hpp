// ShmRegion: a named POSIX shared-memory object with a versioned header, mapped into this process.
// Guarantees: a region is only opened by code built for the same layout kind, version and payload
// size; regions are created 0660 (optionally chgrp'd), never world-writable; a region whose creator
// died is detected as stale and can be reclaimed. Offsets, never pointers, cross process boundaries.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::shm {

inline constexpr std::uint64_t kRegionMagic = 0x5846454C46455221ull;  // "!REFLEFX"-ish tag
inline constexpr std::size_t kCacheLine = 64;

/// The first 256 bytes of every region. Layout version 1 of the header itself.
struct alignas(kCacheLine) RegionHeader {
  std::uint64_t magic;             // kRegionMagic once the creator finished initialising
  std::uint32_t header_version;    // version of this struct (1)
  std::uint32_t layout_version;    // version of the payload layout named by `kind`
  char kind[32];                   // payload layout name, e.g. "reflex.rtdb"
  std::uint64_t payload_size;      // bytes after the header
  std::int32_t creator_pid;
  std::uint32_t reserved0;
  std::uint64_t creator_starttime; // /proc/<pid>/stat field 22, guards against pid reuse
  std::int64_t created_unix_ns;    // wall-clock creation time, for people
  std::atomic<std::uint32_t> ready;  // 0 while initialising, 1 after (release/acquire pair)
  std::uint8_t reserved[256 - 8 - 4 - 4 - 32 - 8 - 4 - 4 - 8 - 8 - 4];
};
static_assert(sizeof(RegionHeader) == 256);
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

struct CreateOptions {
  unsigned mode = 0660;               // world bits are always cleared
  std::optional<gid_t> group;         // chgrp the region to this group (e.g. "reflex")
  bool reclaim_stale = true;          // unlink and recreate a region whose creator is gone
};

/// What is known about an existing region without mapping its payload.
struct RegionInfo {
  bool exists = false;
  bool stale = false;                 // creator process is gone (or was replaced by another)
  pid_t creator_pid = 0;
  std::uint32_t layout_version = 0;
  std::string kind;
  std::uint64_t payload_size = 0;
};

class Region {
 public:
  /// [init-only] Create a new region; fails with already_exists if a live one has that name.
  static Result<Region> create(std::string_view name, std::string_view kind, std::uint32_t layout_version,
                               std::size_t payload_size, const CreateOptions& opts = {});
  /// [init-only] Open an existing region; fails with a message naming both versions or sizes on mismatch.
  static Result<Region> open(std::string_view name, std::string_view kind, std::uint32_t layout_version,
                             std::size_t payload_size);
  /// [non-rt] Remove the name (mappings stay valid until unmapped). not_found is not an error here.
  static Result<void> unlink(std::string_view name);
  /// [non-rt] Look at a region's header: does it exist, is its creator alive.
  static RegionInfo inspect(std::string_view name);

  Region(Region&& o) noexcept;
  Region& operator=(Region&& o) noexcept;
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
  ~Region();

  /// [rt-safe] The payload, 64-byte aligned.
  void* payload() const noexcept { return base_ + sizeof(RegionHeader); }
  std::size_t payload_size() const noexcept { return size_ - sizeof(RegionHeader); }
  const RegionHeader& header() const noexcept { return *reinterpret_cast<const RegionHeader*>(base_); }
  const std::string& name() const noexcept { return name_; }
  bool is_creator() const noexcept { return creator_; }

 private:
  Region(std::string name, std::byte* base, std::size_t size, bool creator) noexcept
      : name_(std::move(name)), base_(base), size_(size), creator_(creator) {}
  std::string name_;
  std::byte* base_ = nullptr;
  std::size_t size_ = 0;
  bool creator_ = false;
};

/// [non-rt] "name" -> "/name"; names may not contain further slashes.
Result<std::string> normalise_name(std::string_view name);

/// [non-rt] Start time of a process (jiffies since boot), 0 if it does not exist.
std::uint64_t process_starttime(pid_t pid);

/// [non-rt] True if `pid` runs and (when starttime != 0) is the same process that had `starttime`.
/// A zombie (dead, not yet reaped by its parent) counts as gone.
bool process_alive(pid_t pid, std::uint64_t starttime = 0);

/// How long an opener waits for a region's creator to finish laying out its payload.
inline constexpr Duration kInitWait = std::chrono::seconds(2);

enum class InitWait : std::uint8_t {
  ready,         // the flag is set: the layout is complete
  timed_out,     // not set within the limit, the creator still alive
  creator_gone,  // not set and the region's creator died: nobody will ever set it
};

/// [init-only] The one "wait until the payload is initialised" of every region kind: poll (5 ms)
/// until `flag` — an initialised word its creator stores 1 into with release after laying out
/// the payload — reads non-zero (acquire), for at most `limit`; stop early when the region
/// `name`'s creator is gone.
InitWait wait_initialised(const std::atomic<std::uint32_t>& flag, std::string_view name, Duration limit = kInitWait);

}  // namespace reflex::shm
