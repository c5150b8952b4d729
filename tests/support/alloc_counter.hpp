// Heap-allocation counter for test binaries that prove "this path does not allocate": a counting
// replacement of the global operator new/new[] (and the matching deletes, over malloc/free).
// Every throwing or nothrow, scalar or array operator new in the binary adds one to allocations().
//
// Use: include this header where allocations() is read, and write
//     REFLEX_TEST_COUNT_ALLOCATIONS();
// at namespace scope in EXACTLY ONE translation unit of each test binary. Replacing operator new
// is a whole-program definition: two TUs that define it break the link, and a binary that defines
// it nowhere counts nothing (so every test that asserts zero also shows once that the counter moves).
// Not counted: aligned new (std::align_val_t), and raw malloc. Binaries that must see malloc too
// (the RT-thread noalloc tests of rt/) hook malloc themselves and do not use this header.
// Hand-written because neither GoogleTest nor the libraries we use offer an allocation counter.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>

// The replacements pair malloc with free by construction; g++ (notably with sanitizers, where it
// inlines them) cannot see that new and delete are both ours and would warn at every delete.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace reflex::test {
namespace detail {
// Constant-initialised, so it is usable from operator new before any dynamic initialisation runs.
inline constinit std::atomic<std::uint64_t> g_allocations{0};
}  // namespace detail

// Number of operator new calls made so far by any thread of this binary. Read it before and after
// the code under test; the difference is what that code allocated (other threads included).
inline std::uint64_t allocations() noexcept { return detail::g_allocations.load(std::memory_order_relaxed); }

}  // namespace reflex::test

// Defines the counting global operator new/new[] and the matching operator delete/delete[]
// (sized and unsized). Once per binary, at namespace scope, followed by a semicolon.
#define REFLEX_TEST_COUNT_ALLOCATIONS()                                                    \
  void* operator new(std::size_t n) {                                                      \
    ::reflex::test::detail::g_allocations.fetch_add(1, std::memory_order_relaxed);         \
    if (void* p = std::malloc(n ? n : 1)) return p;                                        \
    throw std::bad_alloc();                                                                \
  }                                                                                        \
  void* operator new[](std::size_t n) { return ::operator new(n); }                       \
  void operator delete(void* p) noexcept { std::free(p); }                                 \
  void operator delete[](void* p) noexcept { std::free(p); }                               \
  void operator delete(void* p, std::size_t) noexcept { std::free(p); }                    \
  void operator delete[](void* p, std::size_t) noexcept { std::free(p); }                  \
  static_assert(true, "REFLEX_TEST_COUNT_ALLOCATIONS() takes a trailing semicolon")
