// HostTable: reflex-vision's side of a PMAN table. reflex-vision publishes its process table under
// CAMBADA's API — `reflex-pman show`, PMAN_query and PMAN_msgupd of any CAMBADA program see and
// steer it — and hosts processes it did not write: a CAMBADA program that attaches to the table by
// its PMAN name (PMAN_attach) is activated when reflex's dispatcher releases its entry, and its
// PMAN_epilogue completes the release. The table is never ticked: the dispatcher decides (the one
// release rule); the entries carry the dispatcher's timing (periods and phases in frames, deadlines
// in microseconds). The owner is the table's master; its scheduling is left alone.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "linux_side/pman/include/pman.h"
#include "rt/dispatch/timing_change.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"
#include "shared/shm_region.hpp"

namespace reflex::pman {

/// A timing change asked of an entry with PMAN_msgupd, for the dispatcher.
struct TimingRequest {
  dispatch::TimingChange change;
  bool at_next_activation = false;
};

class HostTable {
 public:
  static constexpr int kEntries = PROC_TABLE_SIZE;

  /// [init-only] Create the table of `key` (a crashed owner's is replaced; a running one's refused).
  static Result<HostTable> create(key_t key);
  /// [init-only] Open the existing table of `key` (a host process; it never removes the table).
  static Result<HostTable> attach(key_t key);
  HostTable(HostTable&&) noexcept;
  HostTable& operator=(HostTable&&) noexcept;
  ~HostTable();  // removes the table (SIGINT to no one: hosted programs are stopped by their hosts)

  /// [init-only] Add an entry; its index.
  Result<int> add(std::string_view name, const dispatch::Timing& t, int priority);
  /// [non-rt] The pid attached as entry i (0: none).
  pid_t attached(int i) const noexcept;
  /// [non-rt] Release entry i now (its process gets PMAN_ACTIVATE_SIG). False if none is attached
  /// (a vanished one is detached).
  bool release(int i) noexcept;
  /// [non-rt] Epilogues of entry i so far.
  std::uint32_t epilogues(int i) const noexcept;
  /// [non-rt] Wait until entry i's epilogue count differs from `seen`, at most until `until`
  /// (futex on the count). True if it did.
  bool wait_epilogue(int i, std::uint32_t seen, TimePoint until) const noexcept;
  /// [non-rt] The change PMAN_msgupd asked of entry i since the last call, if any.
  std::optional<TimingRequest> take_change(int i) noexcept;
  /// [non-rt] Entry i's deadline misses (as PMAN counts them).
  unsigned deadline_misses(int i) const noexcept;
  /// [non-rt] The entry named `name`, -1.
  int index_of(std::string_view name) const noexcept;
  /// [non-rt] For an entry reflex runs itself: show its activations and deadline misses.
  void mirror(int i, std::uint64_t activations, std::uint64_t deadline_misses) noexcept;
  const std::string& name() const noexcept;
  PROC_TABLE_TYPE* table() const noexcept { return table_; }

 private:
  HostTable(shm::Region r, PROC_TABLE_TYPE* t) noexcept;
  std::optional<shm::Region> region_;
  PROC_TABLE_TYPE* table_ = nullptr;
  dispatch::Timing mirror_[kEntries]{};      // the timing last forwarded, per entry
  std::uint32_t changes_seen_[kEntries]{};   // ProcExt::timing_changes last seen, per entry
};

/// [non-rt] The region name of the table of `key` ($REFLEX_PMAN_PREFIX or "reflex.pman.", 0x<key>).
std::string table_region_name(key_t key);

}  // namespace reflex::pman
