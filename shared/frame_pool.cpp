// FramePool implementation. Memory orders are commented in pairs; see the protocol in the header.
#include "shared/frame_pool.hpp"

#include <unistd.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <new>
#include <thread>

namespace reflex {

namespace {

constexpr std::uint64_t round_up64(std::uint64_t n) noexcept { return (n + 63) / 64 * 64; }

// Attempts of attach_newest before `contended`: each failed attempt means the writer published
// (at least) one more frame meanwhile, so 64 is far beyond what any frame rate produces.
constexpr int kAttachAttempts = 64;

std::uint64_t effective_frame_bytes(const FramePoolConfig& c) noexcept {
  return c.frame_bytes != 0 ? c.frame_bytes : static_cast<std::uint64_t>(c.stride) * c.height;
}

std::string fourcc_text(std::uint32_t f) {
  std::string s;
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((f >> (8 * i)) & 0xff);
    s += (c >= 32 && c < 127) ? c : '?';
  }
  return s;
}

Result<void> check_config(std::string_view name, const FramePoolConfig& c) {
  const std::string where = "frame pool " + std::string(name) + ": ";
  if (c.slots < 2 || c.slots > kFramePoolMaxSlots)
    return fail(Errc::invalid_argument, where + "slots = " + std::to_string(c.slots) + " must be 2.." +
                                            std::to_string(kFramePoolMaxSlots));
  if (c.max_readers < 1 || c.max_readers > kFramePoolMaxReaders)
    return fail(Errc::invalid_argument, where + "max_readers = " + std::to_string(c.max_readers) + " must be 1.." +
                                            std::to_string(kFramePoolMaxReaders) +
                                            " (REFLEX_MAX_READERS at build time)");
  if (c.width == 0 || c.height == 0)
    return fail(Errc::invalid_argument, where + "width and height must be > 0 (got " + std::to_string(c.width) + "x" +
                                            std::to_string(c.height) + ")");
  if (c.stride < c.width)
    return fail(Errc::invalid_argument, where + "stride = " + std::to_string(c.stride) +
                                            " is shorter than a row of width " + std::to_string(c.width));
  const std::uint64_t need = static_cast<std::uint64_t>(c.stride) * c.height;
  if (c.frame_bytes != 0 && c.frame_bytes < need)
    return fail(Errc::invalid_argument, where + "frame_bytes = " + std::to_string(c.frame_bytes) +
                                            " is less than stride * height = " + std::to_string(need));
  return {};
}

}  // namespace

const char* to_string(PoolError e) noexcept {
  switch (e) {
    case PoolError::no_free_slot: return "no free slot (every slot is attached, being written or newest)";
    case PoolError::bad_slot: return "slot not held by the writer";
    case PoolError::nothing_published: return "no frame published yet";
    case PoolError::no_new_frame: return "no frame newer than requested yet";
    case PoolError::contended: return "writer recycled the newest slot repeatedly; retry";
    case PoolError::bad_reader: return "reader id not registered";
    case PoolError::already_attached: return "reader already attached (detach first)";
    case PoolError::not_attached: return "reader not attached";
    case PoolError::not_writer: return "this handle is not the pool's writer (call become_writer)";
  }
  return "?";
}

std::size_t FramePool::payload_bytes(const FramePoolConfig& c) noexcept {
  const std::uint64_t slot_stride = sizeof(FrameSlotHeader) + round_up64(effective_frame_bytes(c));
  return static_cast<std::size_t>(sizeof(FramePoolHeader) + slot_stride * c.slots +
                                  sizeof(FrameReaderEntry) * c.max_readers);
}

FramePool::FramePool(shm::Region region, const FramePoolConfig& cfg) noexcept
    : region_(std::move(region)), cfg_(cfg) {
  base_ = static_cast<std::uint8_t*>(region_.payload());
  hdr_ = std::launder(reinterpret_cast<FramePoolHeader*>(base_));
}

Result<FramePool> FramePool::create(std::string_view name, const FramePoolConfig& cfg_in,
                                    const shm::CreateOptions& opts) {
  if (auto ok = check_config(name, cfg_in); !ok) return Unexpected<Error>{ok.error()};
  FramePoolConfig cfg = cfg_in;
  cfg.frame_bytes = effective_frame_bytes(cfg_in);
  auto region = shm::Region::create(name, kFramePoolKind, kFramePoolLayoutVersion, payload_bytes(cfg), opts);
  if (!region) return Unexpected<Error>{region.error()};
  auto* base = static_cast<std::uint8_t*>(region->payload());
  // Fresh shm pages are zero; construct the objects that live there.
  auto* h = new (base) FramePoolHeader{};
  h->slots = cfg.slots;
  h->max_readers = cfg.max_readers;
  h->width = cfg.width;
  h->height = cfg.height;
  h->stride = cfg.stride;
  h->fourcc = cfg.fourcc;
  h->frame_bytes = cfg.frame_bytes;
  h->slot_stride = sizeof(FrameSlotHeader) + round_up64(cfg.frame_bytes);
  h->slots_offset = sizeof(FramePoolHeader);
  h->readers_offset = h->slots_offset + h->slot_stride * cfg.slots;
  h->frame_ready.init();
  for (std::uint32_t i = 0; i < cfg.slots; ++i) new (base + h->slots_offset + h->slot_stride * i) FrameSlotHeader{};
  auto* readers = reinterpret_cast<FrameReaderEntry*>(base + h->readers_offset);
  for (std::uint32_t i = 0; i < cfg.max_readers; ++i) {
    new (&readers[i]) FrameReaderEntry{};
    readers[i].attached.store(-1, std::memory_order_relaxed);
  }
  // Release: openers that see initialised == 1 (acquire in open()) see the layout above.
  h->initialised.store(1, std::memory_order_release);
  return FramePool(std::move(*region), cfg);
}

Result<FramePool> FramePool::open(std::string_view name) {
  auto info = shm::Region::inspect(name);
  if (!info.exists)
    return fail(Errc::not_found, "frame pool " + std::string(name) + " does not exist (is the capture process running?)");
  auto region = shm::Region::open(name, kFramePoolKind, kFramePoolLayoutVersion, info.payload_size);
  if (!region) return Unexpected<Error>{region.error()};
  auto* h = std::launder(reinterpret_cast<FramePoolHeader*>(region->payload()));
  // The creator may still be laying the pool out (init-only path: a short poll is fine).
  if (shm::wait_initialised(h->initialised, name) != shm::InitWait::ready)
    return fail(Errc::stale, "frame pool " + region->name() + " was never completely initialised (remove /dev/shm" +
                                 region->name() + ")");
  FramePoolConfig cfg{h->slots, h->max_readers, h->width, h->height, h->stride, h->fourcc, h->frame_bytes};
  if (auto ok = check_config(region->name(), cfg); !ok) return Unexpected<Error>{ok.error()};
  const std::size_t want = payload_bytes(cfg);
  if (want > region->payload_size() || h->slot_stride != sizeof(FrameSlotHeader) + round_up64(cfg.frame_bytes) ||
      h->slots_offset != sizeof(FramePoolHeader) || h->readers_offset != h->slots_offset + h->slot_stride * cfg.slots)
    return fail(Errc::size_mismatch, "frame pool " + region->name() + ": header geometry does not match its size (" +
                                         std::to_string(region->payload_size()) + " bytes, geometry needs " +
                                         std::to_string(want) + ")");
  return FramePool(std::move(*region), cfg);
}

Result<FramePool> FramePool::open(std::string_view name, const FramePoolConfig& expect) {
  auto pool = open(name);
  if (!pool) return pool;
  const auto& got = pool->config();
  std::string diff;
  auto cmp = [&](const char* field, std::uint64_t want, std::uint64_t have, bool text = false) {
    if (want == have) return;
    diff += diff.empty() ? "" : ", ";
    diff += std::string(field) + " is " +
            (text ? fourcc_text(static_cast<std::uint32_t>(have)) : std::to_string(have)) + ", expected " +
            (text ? fourcc_text(static_cast<std::uint32_t>(want)) : std::to_string(want));
  };
  cmp("slots", expect.slots, got.slots);
  cmp("max_readers", expect.max_readers, got.max_readers);
  cmp("width", expect.width, got.width);
  cmp("height", expect.height, got.height);
  cmp("stride", expect.stride, got.stride);
  cmp("fourcc", expect.fourcc, got.fourcc, true);
  cmp("frame_bytes", effective_frame_bytes(expect), got.frame_bytes);
  if (!diff.empty())
    return fail(Errc::size_mismatch, "frame pool " + pool->region().name() + ": " + diff +
                                         " (the capture process and this one read different camera configs)");
  return pool;
}

// ---- writer ----------------------------------------------------------------------------------

Result<void> FramePool::become_writer() {
  const pid_t me = ::getpid();
  const std::uint64_t start = shm::process_starttime(me);
  for (int attempt = 0; attempt < 2; ++attempt) {
    std::int32_t cur = hdr_->writer_pid.load(std::memory_order_acquire);
    if (cur == me) break;  // another handle of this process; the pool has one writer per process
    if (cur != 0 && shm::process_alive(cur, hdr_->writer_starttime.load(std::memory_order_relaxed)))
      return fail(Errc::busy, "frame pool " + region_.name() + " already has a writer, pid " + std::to_string(cur) +
                                  " (one capture process per camera)");
    if (cur != 0) {
      // The dead writer may have died holding slots in WRITING: free them. No reader can be
      // attached to a WRITING slot, and their sequence is 0 (set on acquire), so none will attach.
      for (std::uint32_t i = 0; i < cfg_.slots; ++i) {
        std::uint64_t st = kWriting;
        slot(i).state.compare_exchange_strong(st, 0, std::memory_order_release, std::memory_order_relaxed);
      }
    }
    if (hdr_->writer_pid.compare_exchange_strong(cur, me, std::memory_order_acq_rel)) break;
    if (attempt == 1) return fail(Errc::busy, "frame pool " + region_.name() + ": lost a race to become its writer");
  }
  hdr_->writer_starttime.store(start, std::memory_order_relaxed);
  // Continue numbering after the previous writer's frames; cursor after the newest slot.
  cursor_ = static_cast<std::uint32_t>((hdr_->newest.load(std::memory_order_acquire) & 0xffff) + 1) % cfg_.slots;
  writer_ = true;
  return {};
}

Expected<WriteSlot, PoolError> FramePool::try_acquire() noexcept {
  if (!writer_) return unexpected(PoolError::not_writer);
  const std::uint64_t n = hdr_->newest.load(std::memory_order_relaxed);  // we are its only writer
  const std::int64_t newest_slot = n == 0 ? -1 : static_cast<std::int64_t>(n & 0xffff);
  for (std::uint32_t k = 0; k < cfg_.slots; ++k) {
    const std::uint32_t i = (cursor_ + k) % cfg_.slots;
    if (static_cast<std::int64_t>(i) == newest_slot) continue;  // keep the newest frame readable
    auto& s = slot(i);
    std::uint64_t expected = 0;
    // Acquire pairs with the readers' release fetch_and in detach()/attach retries: their reads
    // of this slot's bytes happen before we overwrite them.
    if (s.state.compare_exchange_strong(expected, kWriting, std::memory_order_acquire, std::memory_order_relaxed)) {
      // Sequence 0 = "content in flux": a reader holding a stale "newest" for this slot can never
      // match it, even if this writer dies half-way and the supervisor frees the slot.
      s.sequence.store(0, std::memory_order_relaxed);
      cursor_ = (i + 1) % cfg_.slots;
      return WriteSlot{i, std::span<std::uint8_t>(slot_data(i), static_cast<std::size_t>(cfg_.frame_bytes))};
    }
  }
  hdr_->acquire_failures.fetch_add(1, std::memory_order_relaxed);
  return unexpected(PoolError::no_free_slot);
}

std::span<std::uint8_t> FramePool::data(std::uint32_t i) noexcept {
  if (i >= cfg_.slots) return {};
  return std::span<std::uint8_t>(slot_data(i), static_cast<std::size_t>(cfg_.frame_bytes));
}

Expected<std::uint64_t, PoolError> FramePool::publish(std::uint32_t i, const FrameInfo& info) noexcept {
  if (!writer_) return unexpected(PoolError::not_writer);
  if (i >= cfg_.slots) return unexpected(PoolError::bad_slot);
  auto& s = slot(i);
  if (s.state.load(std::memory_order_relaxed) != kWriting) return unexpected(PoolError::bad_slot);
  const std::uint64_t seq = hdr_->published.load(std::memory_order_relaxed) + 1;  // we are its only writer
  s.info = info;
  s.info.sequence = seq;
  s.info.arrival_time = Clock::now();  // "frame N ready": the pool owns the arrival stamp
  if (s.info.bytes_used > cfg_.frame_bytes) s.info.bytes_used = static_cast<std::uint32_t>(cfg_.frame_bytes);
  s.sequence.store(seq, std::memory_order_relaxed);
  // Release pairs with the reader's acquire CAS in attach_newest(): data, info and sequence are
  // visible to any reader whose CAS reads this 0.
  s.state.store(0, std::memory_order_release);
  // Release pairs with the reader's acquire load of newest (and the stats readers).
  hdr_->newest.store((seq << kSlotBits) | i, std::memory_order_release);
  hdr_->published.store(seq, std::memory_order_relaxed);
  hdr_->frame_ready.signal();
  return seq;
}

Expected<void, PoolError> FramePool::abandon(std::uint32_t i) noexcept {
  if (!writer_) return unexpected(PoolError::not_writer);
  if (i >= cfg_.slots) return unexpected(PoolError::bad_slot);
  auto& s = slot(i);
  if (s.state.load(std::memory_order_relaxed) != kWriting) return unexpected(PoolError::bad_slot);
  s.state.store(0, std::memory_order_release);  // sequence stays 0: no reader will match it
  return {};
}

// ---- readers ---------------------------------------------------------------------------------

Result<ReaderId> FramePool::register_reader() {
  const pid_t me = ::getpid();
  const std::uint64_t start = shm::process_starttime(me);
  for (ReaderId id = 0; id < cfg_.max_readers; ++id) {
    auto& e = reader(id);
    std::int32_t expected = 0;
    // Acquire pairs with the release store of 0 in unregister/reclaim: the entry's slot bits are
    // clear and its fields reset before we reuse it.
    if (e.pid.compare_exchange_strong(expected, me, std::memory_order_acquire, std::memory_order_relaxed)) {
      e.starttime.store(start, std::memory_order_relaxed);
      e.attached.store(-1, std::memory_order_relaxed);
      e.last_sequence.store(0, std::memory_order_relaxed);
      e.frames.store(0, std::memory_order_relaxed);
      e.skipped.store(0, std::memory_order_relaxed);
      return id;
    }
  }
  std::string pids;
  for (ReaderId id = 0; id < cfg_.max_readers; ++id)
    pids += (id ? ", " : "") + std::to_string(reader(id).pid.load(std::memory_order_relaxed));
  return fail(Errc::no_space, "frame pool " + region_.name() + ": all " + std::to_string(cfg_.max_readers) +
                                  " reader entries are taken (pids " + pids +
                                  "); raise max_readers (and slots >= max_readers + 2) or stop a reader");
}

Expected<FrameRef, PoolError> FramePool::attach_newest(ReaderId id, std::uint64_t min_sequence) noexcept {
  if (id >= cfg_.max_readers) return unexpected(PoolError::bad_reader);
  auto& e = reader(id);
  if (e.pid.load(std::memory_order_relaxed) == 0) return unexpected(PoolError::bad_reader);
  if (e.attached.load(std::memory_order_relaxed) >= 0) return unexpected(PoolError::already_attached);
  const std::uint64_t bit = 1ull << id;
  for (int attempt = 0; attempt < kAttachAttempts; ++attempt) {
    // Acquire pairs with publish()'s release store of newest.
    const std::uint64_t n = hdr_->newest.load(std::memory_order_acquire);
    if (n == 0) return unexpected(PoolError::nothing_published);
    const std::uint64_t seq = n >> kSlotBits;
    const auto i = static_cast<std::uint32_t>(n & 0xffff);
    if (seq < min_sequence) return unexpected(PoolError::no_new_frame);
    auto& s = slot(i);
    std::uint64_t st = s.state.load(std::memory_order_relaxed);
    bool took = false;
    while ((st & kWriting) == 0) {
      // Acquire pairs with publish()'s release store of state 0 (and the RMW chain after it):
      // if the CAS succeeds, the slot's data/info/sequence as published are visible.
      if (s.state.compare_exchange_weak(st, st | bit, std::memory_order_acquire, std::memory_order_relaxed)) {
        took = true;
        break;
      }
    }
    if (!took) continue;  // being rewritten: newest has moved on, reload it
    // With our bit set the writer cannot take the slot, so this check is final.
    if (s.sequence.load(std::memory_order_relaxed) != seq) {
      // Recycled between our load of newest and our CAS. Release pairs with the writer's acquire
      // CAS in try_acquire() (we read nothing, but keep the pairing uniform).
      s.state.fetch_and(~bit, std::memory_order_release);
      continue;
    }
    e.attached.store(static_cast<std::int32_t>(i), std::memory_order_relaxed);
    const std::uint64_t last = e.last_sequence.load(std::memory_order_relaxed);
    const std::uint64_t skipped = (last != 0 && seq > last) ? seq - last - 1 : 0;
    e.last_sequence.store(seq, std::memory_order_relaxed);
    e.frames.store(e.frames.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // sole writer
    e.skipped.store(e.skipped.load(std::memory_order_relaxed) + skipped, std::memory_order_relaxed);
    FrameRef r;
    r.info = s.info;
    r.data = slot_data(i);
    r.bytes = r.info.bytes_used;
    r.width = cfg_.width;
    r.height = cfg_.height;
    r.stride = cfg_.stride;
    r.fourcc = cfg_.fourcc;
    r.sequence = seq;
    r.skipped = skipped;
    r.slot = i;
    return r;
  }
  return unexpected(PoolError::contended);
}

Expected<void, PoolError> FramePool::detach(ReaderId id) noexcept {
  if (id >= cfg_.max_readers) return unexpected(PoolError::bad_reader);
  auto& e = reader(id);
  const std::int32_t i = e.attached.load(std::memory_order_relaxed);
  if (i < 0) return unexpected(PoolError::not_attached);
  e.attached.store(-1, std::memory_order_relaxed);
  // Release pairs with the writer's acquire CAS in try_acquire(): our reads of the frame are done.
  slot(static_cast<std::uint32_t>(i)).state.fetch_and(~(1ull << id), std::memory_order_release);
  return {};
}

void FramePool::release_reader_bit(ReaderId id) noexcept {
  const std::uint64_t bit = 1ull << id;
  for (std::uint32_t i = 0; i < cfg_.slots; ++i) slot(i).state.fetch_and(~bit, std::memory_order_acq_rel);
}

Expected<void, PoolError> FramePool::unregister_reader(ReaderId id) noexcept {
  if (id >= cfg_.max_readers) return unexpected(PoolError::bad_reader);
  auto& e = reader(id);
  if (e.pid.load(std::memory_order_relaxed) == 0) return unexpected(PoolError::bad_reader);
  release_reader_bit(id);
  e.attached.store(-1, std::memory_order_relaxed);
  // Release pairs with register_reader()'s acquire CAS: the bits are clear before reuse.
  e.pid.store(0, std::memory_order_release);
  return {};
}

// ---- supervisor ------------------------------------------------------------------------------

std::size_t FramePool::reclaim_dead_readers() {
  std::size_t n = 0;
  for (ReaderId id = 0; id < cfg_.max_readers; ++id) {
    auto& e = reader(id);
    std::int32_t pid = e.pid.load(std::memory_order_acquire);
    if (pid == 0) continue;
    if (shm::process_alive(pid, e.starttime.load(std::memory_order_relaxed))) continue;
    release_reader_bit(id);
    e.attached.store(-1, std::memory_order_relaxed);
    // Release pairs with register_reader()'s acquire CAS. CAS, not store: never free an entry
    // that someone re-registered meanwhile (it cannot, while pid != 0, but stay exact).
    if (e.pid.compare_exchange_strong(pid, 0, std::memory_order_release, std::memory_order_relaxed)) ++n;
  }
  return n;
}

WaitResult FramePool::wait_newer(std::uint64_t than_sequence, TimePoint deadline) noexcept {
  for (;;) {
    // Read the event before the sequence: a publish after this read changes the event, so the
    // wait below cannot sleep through it.
    const std::uint32_t ev = hdr_->frame_ready.value();
    if (newest_sequence() > than_sequence) return WaitResult::changed;
    if (hdr_->frame_ready.wait(ev, deadline) == WaitResult::timed_out)
      return newest_sequence() > than_sequence ? WaitResult::changed : WaitResult::timed_out;
  }
}

FramePoolStats FramePool::stats() const {
  FramePoolStats st;
  st.published = hdr_->published.load(std::memory_order_relaxed);
  st.acquire_failures = hdr_->acquire_failures.load(std::memory_order_relaxed);
  const std::uint64_t n = hdr_->newest.load(std::memory_order_acquire);
  st.newest_sequence = n >> kSlotBits;
  st.newest_slot = n == 0 ? -1 : static_cast<std::int32_t>(n & 0xffff);
  st.writer_pid = hdr_->writer_pid.load(std::memory_order_relaxed);
  st.slots.reserve(cfg_.slots);
  for (std::uint32_t i = 0; i < cfg_.slots; ++i) {
    const std::uint64_t w = slot(i).state.load(std::memory_order_acquire);
    FramePoolStats::Slot s;
    s.writing = (w & kWriting) != 0;
    s.readers_mask = w & ~kWriting;
    s.refcount = static_cast<std::uint32_t>(std::popcount(s.readers_mask));
    s.sequence = slot(i).sequence.load(std::memory_order_relaxed);
    st.slots.push_back(s);
  }
  for (ReaderId id = 0; id < cfg_.max_readers; ++id) {
    const auto& e = reader(id);
    const std::int32_t pid = e.pid.load(std::memory_order_acquire);
    if (pid == 0) continue;
    st.readers.push_back({id, pid, e.attached.load(std::memory_order_relaxed),
                          e.last_sequence.load(std::memory_order_relaxed), e.frames.load(std::memory_order_relaxed),
                          e.skipped.load(std::memory_order_relaxed)});
  }
  return st;
}

std::string FramePoolStats::to_string() const {
  std::string out;
  char buf[160];
  std::snprintf(buf, sizeof buf, "published %llu  newest seq %llu (slot %d)  acquire failures %llu  writer pid %d\n",
                static_cast<unsigned long long>(published), static_cast<unsigned long long>(newest_sequence),
                newest_slot, static_cast<unsigned long long>(acquire_failures), static_cast<int>(writer_pid));
  out += buf;
  out += "slot  refcount  writing  sequence\n";
  for (std::size_t i = 0; i < slots.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%4zu  %8u  %7s  %8llu\n", i, slots[i].refcount, slots[i].writing ? "yes" : "no",
                  static_cast<unsigned long long>(slots[i].sequence));
    out += buf;
  }
  out += "reader  pid      attached  last seq  frames  skipped\n";
  for (const auto& r : readers) {
    std::snprintf(buf, sizeof buf, "%6u  %-7d  %8d  %8llu  %6llu  %7llu\n", r.id, static_cast<int>(r.pid),
                  r.attached_slot, static_cast<unsigned long long>(r.last_sequence),
                  static_cast<unsigned long long>(r.frames), static_cast<unsigned long long>(r.skipped));
    out += buf;
  }
  return out;
}

}  // namespace reflex
