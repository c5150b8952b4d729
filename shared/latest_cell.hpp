// Latest-value cells: one writer, any number of readers, in any memory (shm or heap). A seqlock
// written to be correct under the C++ memory model, not just on x86: the payload is stored as
// relaxed atomic 64-bit words bracketed by release/acquire fences (Boehm, "Can seqlocks get along
// with programming language memory models?", 2012), so there is no data race and TSan agrees.
// Readers never block the writer; the writer never waits for readers; a reader gets a consistent
// copy or retries, never a torn one. Under TSan (which does not model fences, and g++ refuses them
// with -Werror=tsan) the fences become per-word release stores / acquire loads: the same ordering,
// proved by TSan, slower on weakly ordered CPUs (identical code on x86).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <type_traits>

namespace reflex {

namespace detail {
#if defined(__SANITIZE_THREAD__)
inline constexpr std::memory_order kSeqWordStore = std::memory_order_release;
inline constexpr std::memory_order kSeqWordLoad = std::memory_order_acquire;
inline void seq_fence_release() noexcept {}
inline void seq_fence_acquire() noexcept {}
#else
inline constexpr std::memory_order kSeqWordStore = std::memory_order_relaxed;
inline constexpr std::memory_order kSeqWordLoad = std::memory_order_relaxed;
inline void seq_fence_release() noexcept { std::atomic_thread_fence(std::memory_order_release); }
inline void seq_fence_acquire() noexcept { std::atomic_thread_fence(std::memory_order_acquire); }
#endif
}  // namespace detail

/// A cell of `words` 64-bit payload words. Place with SeqCellRaw::bytes_for(words) bytes.
struct alignas(64) SeqCellRaw {
  std::atomic<std::uint64_t> seq;  // even: stable; odd: write in progress; counts writes * 2
  std::uint64_t words;             // payload size in 64-bit words (set at init)
  std::uint8_t reserved[48];
  // followed by `words` std::atomic<std::uint64_t>

  static constexpr std::size_t bytes_for(std::size_t payload_bytes) noexcept {
    return sizeof(SeqCellRaw) + ((payload_bytes + 7) / 8) * 8;
  }

  /// [init-only] Zero the cell in place.
  static SeqCellRaw* init(void* mem, std::size_t payload_bytes) noexcept {
    auto* c = static_cast<SeqCellRaw*>(mem);
    c->seq.store(0, std::memory_order_relaxed);
    c->words = (payload_bytes + 7) / 8;
    for (std::size_t i = 0; i < c->words; ++i) c->data()[i].store(0, std::memory_order_relaxed);
    return c;
  }

  std::atomic<std::uint64_t>* data() noexcept {
    return reinterpret_cast<std::atomic<std::uint64_t>*>(reinterpret_cast<std::byte*>(this) + sizeof(SeqCellRaw));
  }
  const std::atomic<std::uint64_t>* data() const noexcept {
    return reinterpret_cast<const std::atomic<std::uint64_t>*>(reinterpret_cast<const std::byte*>(this) +
                                                                sizeof(SeqCellRaw));
  }

  /// [rt-safe] Writer only (one writer per cell). Wait-free. `n` <= words * 8.
  void write(const void* src, std::size_t n) noexcept {
    const std::uint64_t s = seq.load(std::memory_order_relaxed);
    seq.store(s + 1, std::memory_order_relaxed);
    // Release fence: the odd seq above becomes visible no later than any payload word below
    // (pairs with the reader's acquire fence before its second seq load).
    detail::seq_fence_release();
    auto* d = data();
    const auto* b = static_cast<const std::byte*>(src);
    std::size_t i = 0;
    for (; (i + 1) * 8 <= n; ++i) {
      std::uint64_t w;
      std::memcpy(&w, b + i * 8, 8);
      d[i].store(w, detail::kSeqWordStore);
    }
    if (i * 8 < n) {
      std::uint64_t w = 0;
      std::memcpy(&w, b + i * 8, n - i * 8);
      d[i].store(w, detail::kSeqWordStore);
    }
    // Release store: the payload words are visible before the even seq (pairs with the reader's
    // acquire load of seq at the start of its read).
    seq.store(s + 2, std::memory_order_release);
  }

  /// [rt-safe] Any reader. One attempt: false if a write overlapped (caller retries).
  bool try_read(void* dst, std::size_t n, std::uint64_t* seq_out = nullptr) const noexcept {
    const std::uint64_t s1 = seq.load(std::memory_order_acquire);  // pairs with writer's final release store
    if (s1 & 1u) return false;
    const auto* d = data();
    auto* b = static_cast<std::byte*>(dst);
    std::size_t i = 0;
    for (; (i + 1) * 8 <= n; ++i) {
      const std::uint64_t w = d[i].load(detail::kSeqWordLoad);
      std::memcpy(b + i * 8, &w, 8);
    }
    if (i * 8 < n) {
      const std::uint64_t w = d[i].load(detail::kSeqWordLoad);
      std::memcpy(b + i * 8, &w, n - i * 8);
    }
    // Acquire fence: the payload loads above happen before the seq re-load below (pairs with the
    // writer's release fence after it made seq odd).
    detail::seq_fence_acquire();
    const std::uint64_t s2 = seq.load(std::memory_order_relaxed);
    if (seq_out) *seq_out = s1;
    return s1 == s2;
  }

  /// [rt-safe] Any reader: retries until consistent. Lock-free (bounded by the writer's rate).
  std::uint64_t read(void* dst, std::size_t n) const noexcept {
    std::uint64_t s = 0;
    while (!try_read(dst, n, &s)) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    return s;
  }

  /// [rt-safe] Number of completed writes so far.
  std::uint64_t version() const noexcept { return seq.load(std::memory_order_acquire) / 2; }

  /// [init-only] A new writer taking over from a dead one (killed mid-write leaves seq odd and
  /// every reader retrying): make seq even again. Only when no other writer can exist.
  void repair() noexcept {
    const std::uint64_t s = seq.load(std::memory_order_relaxed);
    if (s & 1u) seq.store(s + 1, std::memory_order_release);
  }
};
static_assert(sizeof(SeqCellRaw) == 64);

/// Typed cell for a trivially copyable T; the storage is a SeqCellRaw.
template <class T>
class LatestCell {
  static_assert(std::is_trivially_copyable_v<T>);

 public:
  static constexpr std::size_t bytes() noexcept { return SeqCellRaw::bytes_for(sizeof(T)); }
  /// [init-only] mem: 64-byte aligned, bytes() long.
  static LatestCell create(void* mem) noexcept { return LatestCell(SeqCellRaw::init(mem, sizeof(T))); }
  static LatestCell attach(void* mem) noexcept { return LatestCell(static_cast<SeqCellRaw*>(mem)); }
  /// [init-only] Does the cell in `mem` (read from shared memory: not trusted) hold a T?
  static bool fits(const void* mem) noexcept { return static_cast<const SeqCellRaw*>(mem)->words * 8 >= sizeof(T); }

  /// [rt-safe] Single writer.
  void write(const T& v) noexcept { raw_->write(&v, sizeof(T)); }
  /// [rt-safe] Consistent copy; retries while a write overlaps.
  T read() const noexcept {
    T v;
    raw_->read(&v, sizeof(T));
    return v;
  }
  /// [rt-safe] One attempt, never spins.
  bool try_read(T& out) const noexcept { return raw_->try_read(&out, sizeof(T)); }
  std::uint64_t version() const noexcept { return raw_->version(); }
  /// [init-only] See SeqCellRaw::repair.
  void repair() noexcept { raw_->repair(); }

 private:
  explicit LatestCell(SeqCellRaw* r) noexcept : raw_(r) {}
  SeqCellRaw* raw_;
};

/// Heap-owned cell, for threads in one process.
template <class T>
class LocalLatestCell {
 public:
  LocalLatestCell()
      : mem_(static_cast<std::byte*>(std::aligned_alloc(64, (LatestCell<T>::bytes() + 63) / 64 * 64))),
        cell_(LatestCell<T>::create(mem_)) {}
  ~LocalLatestCell() { std::free(mem_); }
  LocalLatestCell(const LocalLatestCell&) = delete;
  LocalLatestCell& operator=(const LocalLatestCell&) = delete;
  LatestCell<T>& cell() noexcept { return cell_; }

 private:
  std::byte* mem_;
  LatestCell<T> cell_;
};

}  // namespace reflex
