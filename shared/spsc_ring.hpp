// SpscRing<T>: a bounded single-producer single-consumer ring that lives in any memory — a shm
// region shared by two processes, or the heap. Wait-free try_push/try_pop; capacity a power of two
// fixed at create time; head and tail on separate cache lines; each side keeps its own index and
// a cache of the other's in its process-local handle (rigtorp's design), so the common case only
// stores to its own shared line and reads the other's when the cache runs out. A handle is used
// by ONE side: its own index is taken from the shared header when it is attached (a restarted
// process continues where its predecessor stopped).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <type_traits>

#include "shared/expected.hpp"

namespace reflex {

inline constexpr std::size_t kCacheLineSize = 64;

/// The shared part of a ring: this header, then `capacity` slots of T. Version it with the
/// region that holds it (kSpscLayoutVersion).
struct alignas(kCacheLineSize) SpscRingHeader {
  std::uint64_t capacity;   // power of two
  std::uint64_t elem_size;  // sizeof(T), checked on attach
  std::uint8_t reserved0[kCacheLineSize - 16];
  alignas(kCacheLineSize) std::atomic<std::uint64_t> head;  // next slot to write; written by producer only
  std::uint8_t reserved1[kCacheLineSize - 8];
  alignas(kCacheLineSize) std::atomic<std::uint64_t> tail;  // next slot to read; written by consumer only
  std::uint8_t reserved2[kCacheLineSize - 8];
};
static_assert(sizeof(SpscRingHeader) == 3 * kCacheLineSize);
static_assert(offsetof(SpscRingHeader, tail) - offsetof(SpscRingHeader, head) >= kCacheLineSize);
static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "the ring must be lock-free across processes");
inline constexpr std::uint32_t kSpscLayoutVersion = 1;

enum class RingError { bad_capacity, bad_alignment, too_small, elem_size_mismatch };

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "ring elements cross processes: trivially copyable only");

 public:
  /// Bytes needed for a ring of `capacity` elements (header + slots).
  static constexpr std::size_t bytes_for(std::size_t capacity) noexcept {
    return sizeof(SpscRingHeader) + capacity * sizeof(T);
  }

  /// [init-only] Initialise a ring in `mem` (64-byte aligned, >= bytes_for(capacity)). Not thread-safe:
  /// do it before the other side attaches.
  static Expected<SpscRing, RingError> create(void* mem, std::size_t bytes, std::size_t capacity) noexcept {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0) return unexpected(RingError::bad_capacity);
    if (reinterpret_cast<std::uintptr_t>(mem) % kCacheLineSize != 0) return unexpected(RingError::bad_alignment);
    if (bytes < bytes_for(capacity)) return unexpected(RingError::too_small);
    auto* h = new (mem) SpscRingHeader{};
    h->capacity = capacity;
    h->elem_size = sizeof(T);
    h->head.store(0, std::memory_order_relaxed);
    h->tail.store(0, std::memory_order_relaxed);
    return SpscRing(h);
  }

  /// [init-only] Attach to a ring created (possibly by another process) in `mem`.
  static Expected<SpscRing, RingError> attach(void* mem, std::size_t bytes) noexcept {
    if (reinterpret_cast<std::uintptr_t>(mem) % kCacheLineSize != 0) return unexpected(RingError::bad_alignment);
    if (bytes < sizeof(SpscRingHeader)) return unexpected(RingError::too_small);
    auto* h = std::launder(reinterpret_cast<SpscRingHeader*>(mem));
    if (h->elem_size != sizeof(T)) return unexpected(RingError::elem_size_mismatch);
    if (h->capacity < 2 || (h->capacity & (h->capacity - 1)) != 0) return unexpected(RingError::bad_capacity);
    if (bytes < bytes_for(h->capacity)) return unexpected(RingError::too_small);
    return SpscRing(h);
  }

  /// [rt-safe] Producer side only. False if full. Wait-free.
  bool try_push(const T& v) noexcept {
    const std::uint64_t head = head_;  // our own index: never read back from the shared line
    SpscRingHeader* const h = h_;      // locals: the slot copy below cannot alias them
    if (head == free_end_) [[unlikely]] {
      // Acquire pairs with the consumer's release store of tail: its reads of the slot are done.
      free_end_ = h->tail.load(std::memory_order_acquire) + capacity_;
      if (head == free_end_) return false;
    }
    T* const slot = slots_ + (head & mask_);
    head_ = head + 1;
    std::memcpy(static_cast<void*>(slot), &v, sizeof(T));
    // Release pairs with the consumer's acquire load of head: the slot's bytes are visible first.
    h->head.store(head + 1, std::memory_order_release);
    return true;
  }

  /// [rt-safe] Consumer side only. False if empty. Wait-free.
  bool try_pop(T& out) noexcept {
    const std::uint64_t tail = tail_;  // our own index: never read back from the shared line
    SpscRingHeader* const h = h_;
    if (tail == head_cache_) [[unlikely]] {
      // Acquire pairs with the producer's release store of head.
      head_cache_ = h->head.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    const T* const slot = slots_ + (tail & mask_);
    tail_ = tail + 1;
    std::memcpy(&out, slot, sizeof(T));
    // Release pairs with the producer's acquire load of tail: our read of the slot happened first.
    h->tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// [rt-safe] Approximate fill level (exact when called by either side with the other idle).
  std::size_t size_approx() const noexcept {
    const auto head = h_->head.load(std::memory_order_acquire);
    const auto tail = h_->tail.load(std::memory_order_acquire);
    return static_cast<std::size_t>(head - tail);
  }
  bool empty_approx() const noexcept { return size_approx() == 0; }
  std::size_t capacity() const noexcept { return static_cast<std::size_t>(capacity_); }

 private:
  explicit SpscRing(SpscRingHeader* h) noexcept
      : h_(h), slots_(reinterpret_cast<T*>(reinterpret_cast<std::byte*>(h) + sizeof(SpscRingHeader))),
        capacity_(h->capacity), mask_(h->capacity - 1),
        head_(h->head.load(std::memory_order_acquire)), free_end_(h->tail.load(std::memory_order_acquire) + capacity_),
        tail_(h->tail.load(std::memory_order_acquire)), head_cache_(h->head.load(std::memory_order_acquire)) {}
  // Read-only after attach (capacity and mask copied: the shared header line is never read on the
  // hot path).
  SpscRingHeader* h_;
  T* slots_;
  std::uint64_t capacity_;
  std::uint64_t mask_;
  // Producer-private line: its own index and its cached view of the consumer's (rigtorp's trick).
  alignas(kCacheLineSize) std::uint64_t head_;
  std::uint64_t free_end_;  // the consumer's tail as last read + capacity: we may write up to here
  // Consumer-private line.
  alignas(kCacheLineSize) std::uint64_t tail_;
  std::uint64_t head_cache_;
};

}  // namespace reflex
