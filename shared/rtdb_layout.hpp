// RTDB shared-memory layout: one region holds every agent's area; per (agent, item) an ItemHeader and
// two SeqCellRaw cells whose payload is [write time][write number][item bytes], so a reader gets
// value, time and version of one write, and never waits for a writer preempted mid-write.
// Offsets only (no pointers); header with layout version, config hash and reserved bytes.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "shared/clock.hpp"
#include "shared/latest_cell.hpp"

#ifndef REFLEX_MAX_AGENTS
#define REFLEX_MAX_AGENTS 8
#endif
#ifndef REFLEX_MAX_ITEMS
#define REFLEX_MAX_ITEMS 100
#endif

namespace reflex::rtdb_layout {

inline constexpr char kKind[] = "reflex.rtdb";
/// Bump on any change to the structs below or to the cell payload format.
inline constexpr std::uint32_t kLayoutVersion = 3;  // 2: two cells per item; 3: 100 items, usage lock
inline constexpr std::size_t kMaxAgents = REFLEX_MAX_AGENTS;
inline constexpr std::size_t kMaxItems = REFLEX_MAX_ITEMS;
static_assert(kMaxItems >= 100, "CAMBADA's MAX_RECS is 100: reflex stores at least as many items");
/// The largest item and the largest region this build accepts (a table or a probe asking for more
/// is refused with the file and line, not truncated or allocated).
inline constexpr std::size_t kMaxItemBytes = std::size_t{16} << 20;
inline constexpr std::size_t kMaxRegionBytes = std::size_t{1} << 30;
inline constexpr std::size_t kNameLen = 32;      // names incl. NUL
inline constexpr std::int32_t kNoSlot = -1;

/// Slot flags.
inline constexpr std::uint32_t kShared = 1u;     // published by the team bridge
inline constexpr std::uint32_t kLocal = 2u;      // stays on the robot

/// One per agent, in declaration order.
struct AgentRecord {
  char name[kNameLen];
  std::uint32_t n_slots;        // items stored for this agent in this region
  std::uint32_t first_slot;     // index of its first SlotRecord
  std::uint8_t reserved[24];
};
static_assert(sizeof(AgentRecord) == 64 && std::is_trivially_copyable_v<AgentRecord>);

/// One per stored (agent, item).
struct SlotRecord {
  char item_name[kNameLen];
  std::uint32_t agent;
  std::uint32_t item;           // item id = declaration order in rtdb.conf
  std::uint32_t size;           // item bytes (without the time stamp)
  std::uint32_t period_ms;      // 0: not published periodically
  std::uint32_t flags;          // kShared | kLocal
  std::uint32_t reserved0;
  std::uint64_t cell_offset;    // item block (ItemHeader + 2 cells), from the payload start, 64-aligned
};
static_assert(sizeof(SlotRecord) == 64 && std::is_trivially_copyable_v<SlotRecord>);

/// At offset 0 of the region payload. Followed by AgentRecord[n_agents], SlotRecord[n_slots], cells.
struct alignas(64) DbHeader {
  std::atomic<std::uint32_t> ready;  // 0 while the creator initialises, 1 after (release/acquire)
  std::uint32_t layout_version;      // kLayoutVersion (the region header carries it too)
  std::uint32_t n_agents;
  std::uint32_t n_items;             // items declared in the config
  std::uint32_t n_slots;
  std::uint32_t self_agent;          // the agent this region belongs to
  std::uint64_t config_hash;         // FNV-1a of the slot table: refuses a region built from another config
  std::uint64_t agents_offset;       // AgentRecord[n_agents]
  std::uint64_t slots_offset;        // SlotRecord[n_slots]
  std::uint64_t cells_offset;        // first cell
  std::uint64_t total_bytes;         // whole payload
  std::uint8_t reserved[192];
  std::int32_t index[kMaxAgents][kMaxItems];  // slot number or kNoSlot
};
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(offsetof(DbHeader, index) == 256);
static_assert(sizeof(DbHeader) % 64 == 0);

/// Per stored item: an ItemHeader and two SeqCellRaw cells. The writer alternates between the
/// cells and then publishes the number of its last complete write in `latest`; readers read the
/// cell of `latest`. So a writer preempted (or killed) in the middle of a write never makes a
/// reader wait or fail: the other cell holds the previous complete value. A reader retries only
/// if the writer completes two writes during one read.
struct alignas(64) ItemHeader {
  std::atomic<std::uint64_t> latest;     // number of the last complete write (0: none); its cell: latest % 2
  std::atomic<std::int32_t> writer_pid;  // process of the last writer, to reclaim a cell it left odd
  std::uint32_t reserved0;
  std::uint8_t reserved[48];
};
static_assert(sizeof(ItemHeader) == 64);
static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::int32_t>::is_always_lock_free);

/// Cell payload words: [0] write time (Clock::time_point ticks; for team-mates' items the reception
/// time minus the age at the sender), [1] write number, [2...] the item's bytes.
inline constexpr std::size_t kStampWords = 2;

constexpr std::size_t round_up64(std::size_t n) noexcept { return (n + 63) / 64 * 64; }

/// Bytes of one cell of an item of `item_size` bytes (64-byte aligned).
constexpr std::size_t cell_stride(std::size_t item_size) noexcept {
  return round_up64(SeqCellRaw::bytes_for(kStampWords * 8 + item_size));
}
/// Bytes of one item block: header + two cells.
constexpr std::size_t item_bytes(std::size_t item_size) noexcept {
  return sizeof(ItemHeader) + 2 * cell_stride(item_size);
}

/// A stored item, resolved to this process's addresses (never stored in shm).
struct ItemRef {
  ItemHeader* header = nullptr;
  std::size_t size = 0;  // item bytes
  SeqCellRaw* cell(std::uint64_t k) const noexcept {
    return reinterpret_cast<SeqCellRaw*>(reinterpret_cast<std::byte*>(header) + sizeof(ItemHeader) +
                                         (k & 1u) * cell_stride(size));
  }
};

/// [init-only] Zero an item block in place.
inline ItemRef init_item(void* block, std::size_t item_size) noexcept {
  auto* h = static_cast<ItemHeader*>(block);
  h->latest.store(0, std::memory_order_relaxed);
  h->writer_pid.store(0, std::memory_order_relaxed);
  ItemRef r{h, item_size};
  SeqCellRaw::init(r.cell(0), kStampWords * 8 + item_size);
  SeqCellRaw::init(r.cell(1), kStampWords * 8 + item_size);
  return r;
}

/// Results small enough for RT paths.
enum class WriteStatus : std::uint8_t {
  ok,
  busy,    // the next cell is odd: another writer is in it, or one died in it (see writer_pid)
};
enum class ReadStatus : std::uint8_t { ok, empty, retry };

/// [rt-safe] Publish (time, bytes) as the next write of the item. Never waits for readers.
/// One producer per item (the caller's contract); the cell is claimed with a CAS from even to odd
/// so that a second concurrent writer gets `busy` instead of corrupting it. Per cell the protocol
/// is SeqCellRaw::write's (Boehm 2012), including its TSan variant (detail::kSeqWord*).
inline WriteStatus write_item(const ItemRef& it, TimePoint t, const void* src, std::size_t n,
                              std::int32_t pid) noexcept {
  ItemHeader& h = *it.header;
  // Acquire: a writer process that replaces a dead one sees the count its predecessor published.
  const std::uint64_t w = h.latest.load(std::memory_order_acquire);
  SeqCellRaw& c = *it.cell(w + 1);
  std::uint64_t s = c.seq.load(std::memory_order_relaxed);
  if (s & 1u) return WriteStatus::busy;
  if (h.writer_pid.load(std::memory_order_relaxed) != pid) h.writer_pid.store(pid, std::memory_order_relaxed);
  if (!c.seq.compare_exchange_strong(s, s + 1, std::memory_order_relaxed, std::memory_order_relaxed))
    return WriteStatus::busy;
  // Release fence: the odd seq is visible no later than any payload word below (pairs with the
  // reader's acquire fence before its second seq load).
  detail::seq_fence_release();
  auto* d = c.data();
  d[0].store(static_cast<std::uint64_t>(t.time_since_epoch().count()), detail::kSeqWordStore);
  d[1].store(w + 1, detail::kSeqWordStore);
  const auto* b = static_cast<const std::byte*>(src);
  std::size_t i = 0;
  for (; (i + 1) * 8 <= n; ++i) {
    std::uint64_t x;
    std::memcpy(&x, b + i * 8, 8);
    d[kStampWords + i].store(x, detail::kSeqWordStore);
  }
  if (i * 8 < n) {
    std::uint64_t x = 0;
    std::memcpy(&x, b + i * 8, n - i * 8);
    d[kStampWords + i].store(x, detail::kSeqWordStore);
  }
  // Release store: payload before the even seq (pairs with the reader's first acquire seq load).
  c.seq.store(s + 2, std::memory_order_release);
  // Release store: the complete cell before the new count (pairs with the reader's acquire load).
  h.latest.store(w + 1, std::memory_order_release);
  return WriteStatus::ok;
}

/// [rt-safe] One read attempt of the newest complete write. On ok, `t`, `dst[0..n)` and `version`
/// (the write's number, 1 = first) all come from one write.
inline ReadStatus try_read_item(const ItemRef& it, TimePoint& t, void* dst, std::size_t n,
                                std::uint64_t& version) noexcept {
  // Acquire: pairs with the writer's release store of latest; the cell it names is complete.
  const std::uint64_t w = it.header->latest.load(std::memory_order_acquire);
  if (w == 0) return ReadStatus::empty;
  const SeqCellRaw& c = *it.cell(w);
  const std::uint64_t s1 = c.seq.load(std::memory_order_acquire);  // pairs with the writer's final seq release
  if (s1 & 1u) return ReadStatus::retry;  // the writer lapped us (two writes since our load of latest)
  const auto* d = c.data();
  const std::uint64_t w0 = d[0].load(detail::kSeqWordLoad);
  const std::uint64_t w1 = d[1].load(detail::kSeqWordLoad);
  auto* b = static_cast<std::byte*>(dst);
  std::size_t i = 0;
  for (; (i + 1) * 8 <= n; ++i) {
    const std::uint64_t x = d[kStampWords + i].load(detail::kSeqWordLoad);
    std::memcpy(b + i * 8, &x, 8);
  }
  if (i * 8 < n) {
    const std::uint64_t x = d[kStampWords + i].load(detail::kSeqWordLoad);
    std::memcpy(b + i * 8, &x, n - i * 8);
  }
  // Acquire fence: the payload loads happen before the seq re-load (pairs with the writer's
  // release fence after it made seq odd).
  detail::seq_fence_acquire();
  if (c.seq.load(std::memory_order_relaxed) != s1) return ReadStatus::retry;
  t = TimePoint(Duration(static_cast<Duration::rep>(w0)));
  version = w1;
  return ReadStatus::ok;
}

/// [non-rt] Give up the write a dead process left in the item's next cell (seq odd -> even), so
/// that the next write can proceed. The caller has checked that writer_pid is gone. Readers never
/// look at that cell until a later complete write publishes it.
inline bool abandon_dead_write(const ItemRef& it) noexcept {
  const std::uint64_t w = it.header->latest.load(std::memory_order_acquire);
  SeqCellRaw& c = *it.cell(w + 1);
  std::uint64_t s = c.seq.load(std::memory_order_relaxed);
  return (s & 1u) && c.seq.compare_exchange_strong(s, s + 1, std::memory_order_relaxed, std::memory_order_relaxed);
}

/// [rt-safe] The item block of slot `s`, given the payload base.
inline ItemRef item_at(void* payload, const SlotRecord& s) noexcept {
  return ItemRef{reinterpret_cast<ItemHeader*>(static_cast<std::byte*>(payload) + s.cell_offset), s.size};
}

}  // namespace reflex::rtdb_layout
