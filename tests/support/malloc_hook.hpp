// Whole-heap hook for no-allocation proofs: REFLEX_TEST_HOOK_MALLOC(on_alloc, on_free) replaces
// malloc/calloc/realloc/free (forwarding to glibc's __libc_* entry points) and operator
// new/delete in the test binary, calling on_alloc() / on_free() — the test's own predicates, e.g.
// "count if this thread is an RT thread". Unlike tests/support/alloc_counter.hpp (operator new
// only) it also sees C allocations. Use the macro in exactly one translation unit of a binary,
// never under ASan (the sanitizer must own malloc itself: label such tests no-asan).
#pragma once

#include <cstddef>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

#define REFLEX_TEST_HOOK_MALLOC(on_alloc, on_free)                                                \
  extern "C" void* malloc(std::size_t n) { on_alloc(); return __libc_malloc(n); }                 \
  extern "C" void* calloc(std::size_t n, std::size_t m) { on_alloc(); return __libc_calloc(n, m); } \
  extern "C" void* realloc(void* p, std::size_t n) { on_alloc(); return __libc_realloc(p, n); }   \
  extern "C" void free(void* p) { if (p) on_free(); __libc_free(p); }                               \
  void* operator new(std::size_t n) {                                                               \
    on_alloc();                                                                                     \
    if (void* p = __libc_malloc(n ? n : 1)) return p;                                               \
    throw std::bad_alloc();                                                                         \
  }                                                                                                 \
  void* operator new[](std::size_t n) { return operator new(n); }                                   \
  void operator delete(void* p) noexcept { if (p) on_free(); __libc_free(p); }                      \
  void operator delete[](void* p) noexcept { operator delete(p); }                                  \
  void operator delete(void* p, std::size_t) noexcept { operator delete(p); }                       \
  void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }
