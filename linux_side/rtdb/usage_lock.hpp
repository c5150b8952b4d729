// UsageLock: who is using a shm region. Every process that opens an RTDB region holds a shared
// flock(2) on it for as long as it has it open; the kernel releases it when the process exits or
// dies. So "a non-blocking exclusive lock succeeds" means "nobody uses this region": with a dead
// creator, it was left by a crashed run. flock, not a pid list in the region: a crash cannot leave
// a stale entry behind, and the region's bytes (which may be damaged) are not trusted for it.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "shared/error.hpp"
#include "shared/shm_region.hpp"

namespace reflex::rtdb {

/// Who created a region and when: tells two regions of one name apart.
struct RegionIdentity {
  std::uint64_t magic = 0;
  std::int32_t creator_pid = 0;
  std::uint64_t creator_starttime = 0;
  std::int64_t created_unix_ns = 0;
  static RegionIdentity of(const shm::RegionHeader& h) noexcept {
    return {h.magic, h.creator_pid, h.creator_starttime, h.created_unix_ns};
  }
  friend bool operator==(const RegionIdentity&, const RegionIdentity&) = default;
};

class UsageLock {
 public:
  /// [init-only] Open the region by name and hold a shared lock on it (waits while a cleaner holds
  /// it exclusively, at most ~1 s).
  static Result<UsageLock> shared(std::string_view region_name);
  /// [non-rt] An exclusive lock if nobody holds the region (busy otherwise, not_found if it is gone).
  static Result<UsageLock> try_exclusive(std::string_view region_name);
  /// [non-rt] Does any open file description (of any process, this one included) hold a lock on it?
  static bool held_by_others(std::string_view region_name);
  /// [non-rt] Processes that have the region open (their /proc/<pid>/fd), best effort, sorted.
  static std::vector<pid_t> users(std::string_view region_name);

  UsageLock() = default;
  UsageLock(UsageLock&& o) noexcept;
  UsageLock& operator=(UsageLock&& o) noexcept;
  UsageLock(const UsageLock&) = delete;
  UsageLock& operator=(const UsageLock&) = delete;
  ~UsageLock();

  /// [non-rt] The locked file's identity (zero if it has no complete header). A region removed and
  /// recreated between mapping it and locking it has another identity than the mapping.
  RegionIdentity identity() const;
  /// [non-rt] Is the locked file still the one that has the name (not unlinked/replaced)?
  bool still_named(std::string_view region_name) const;

 private:
  explicit UsageLock(int fd) noexcept : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace reflex::rtdb
