// ItemStore: the bridge's view of the local RTDB — read our own items with their age, store a
// team-mate's item with its age at the sender. A seam: RtdbStore (rtdb_store.hpp) is the real one,
// tests may use an in-memory store.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "shared/clock.hpp"

namespace reflex::team {

/// One of our own items as read for sending.
struct OwnSample {
  Duration age;            // now - its write time
  std::uint64_t version;   // completed writes of it (a new value has a higher one)
};

class ItemStore {
 public:
  virtual ~ItemStore() = default;
  /// [non-rt] Copy our own item `id` into `out` (exactly its size); its age now and version, or
  /// nullopt if it was never written (nothing to publish yet).
  virtual std::optional<OwnSample> read_own(int id, std::span<std::byte> out) noexcept = 0;
  /// [non-rt] Store team-mate `agent`'s item `id`, whose age at the sender was `age_at_sender`;
  /// later reads report age_at_sender + time since this call. False if the store refused it.
  /// [non-rt, thread-safe] called from DDS's receive thread (a listener) — the RTDB's remote write
  /// is lock-free.
  virtual bool write_remote(int agent, int id, std::span<const std::byte> bytes, Duration age_at_sender) noexcept = 0;
};

}  // namespace reflex::team
