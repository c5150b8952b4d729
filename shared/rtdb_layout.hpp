// RTDB shared-memory layout: one region holds every agent's area; per (agent, item) one SeqCellRaw
// whose payload is [write TimePoint][item bytes], so a reader gets value and time from the same
// write or retries. Offsets only (no pointers); header with layout version, config hash, reserved.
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
#define REFLEX_MAX_ITEMS 64
#endif

namespace reflex::rtdb_layout {

inline constexpr char kKind[] = "reflex.rtdb";
/// Bump on any change to the structs below or to the cell payload format.
inline constexpr std::uint32_t kLayoutVersion = 1;
inline constexpr std::size_t kMaxAgents = REFLEX_MAX_AGENTS;
inline constexpr std::size_t kMaxItems = REFLEX_MAX_ITEMS;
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
  std::uint64_t cell_offset;    // from the start of the payload (DbHeader), 64-byte aligned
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

/// The first payload word of every cell: the write time (for remote items: reception − age at sender).
struct CellStamp {
  TimePoint write_time;
};
static_assert(sizeof(CellStamp) == 8 && std::is_trivially_copyable_v<CellStamp>);

constexpr std::size_t round_up64(std::size_t n) noexcept { return (n + 63) / 64 * 64; }

/// Bytes one cell of an item of `item_size` bytes occupies (64-byte aligned).
constexpr std::size_t cell_bytes(std::size_t item_size) noexcept {
  return round_up64(SeqCellRaw::bytes_for(sizeof(CellStamp) + item_size));
}

/// Write results, small enough for RT paths.
enum class WriteStatus : std::uint8_t { ok, busy };

/// [rt-safe] Publish (time, bytes) into a cell laid out by cell_bytes(n). Never waits for readers.
/// Claims the cell with a CAS from even to odd, so that a second concurrent writer (a bug in the
/// caller: each item has one producer) gets `busy` instead of corrupting the seqlock; otherwise the
/// protocol is SeqCellRaw::write's (Boehm 2012), with the stamp in payload word 0.
inline WriteStatus write_item(SeqCellRaw& c, TimePoint t, const void* src, std::size_t n) noexcept {
  std::uint64_t s = c.seq.load(std::memory_order_relaxed);
  if ((s & 1u) || !c.seq.compare_exchange_strong(s, s + 1, std::memory_order_relaxed, std::memory_order_relaxed))
    return WriteStatus::busy;
  // Release fence: the odd seq is visible no later than any payload word below (pairs with the
  // reader's acquire fence before its second seq load).
  std::atomic_thread_fence(std::memory_order_release);
  auto* d = c.data();
  d[0].store(static_cast<std::uint64_t>(t.time_since_epoch().count()), std::memory_order_relaxed);
  const auto* b = static_cast<const std::byte*>(src);
  std::size_t i = 0;
  for (; (i + 1) * 8 <= n; ++i) {
    std::uint64_t w;
    std::memcpy(&w, b + i * 8, 8);
    d[1 + i].store(w, std::memory_order_relaxed);
  }
  if (i * 8 < n) {
    std::uint64_t w = 0;
    std::memcpy(&w, b + i * 8, n - i * 8);
    d[1 + i].store(w, std::memory_order_relaxed);
  }
  // Release store: payload before the even seq (pairs with the reader's first acquire load).
  c.seq.store(s + 2, std::memory_order_release);
  return WriteStatus::ok;
}

/// [rt-safe] One read attempt: false if a write overlapped (or is in progress). On true, `t`,
/// `dst[0..n)` and `*seq_out` (even; seq/2 = number of completed writes) come from one write.
inline bool try_read_item(const SeqCellRaw& c, TimePoint& t, void* dst, std::size_t n,
                          std::uint64_t* seq_out) noexcept {
  const std::uint64_t s1 = c.seq.load(std::memory_order_acquire);  // pairs with the writer's final release
  if (s1 & 1u) return false;
  const auto* d = c.data();
  const std::uint64_t w0 = d[0].load(std::memory_order_relaxed);
  auto* b = static_cast<std::byte*>(dst);
  std::size_t i = 0;
  for (; (i + 1) * 8 <= n; ++i) {
    const std::uint64_t w = d[1 + i].load(std::memory_order_relaxed);
    std::memcpy(b + i * 8, &w, 8);
  }
  if (i * 8 < n) {
    const std::uint64_t w = d[1 + i].load(std::memory_order_relaxed);
    std::memcpy(b + i * 8, &w, n - i * 8);
  }
  // Acquire fence: the payload loads happen before the seq re-load (pairs with the writer's
  // release fence after it made seq odd).
  std::atomic_thread_fence(std::memory_order_acquire);
  const std::uint64_t s2 = c.seq.load(std::memory_order_relaxed);
  if (s1 != s2) return false;
  t = TimePoint(Duration(static_cast<Duration::rep>(w0)));
  if (seq_out) *seq_out = s1;
  return true;
}

/// [rt-safe] The cell of slot `s`, given the payload base.
inline SeqCellRaw* cell_at(void* payload, const SlotRecord& s) noexcept {
  return reinterpret_cast<SeqCellRaw*>(static_cast<std::byte*>(payload) + s.cell_offset);
}

}  // namespace reflex::rtdb_layout
