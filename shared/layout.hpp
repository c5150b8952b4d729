// Small helpers every shared-memory layout of reflex uses: 64-byte rounding and fixed-size,
// NUL-terminated name fields (copied in, and read back bounded — a name read from shm is never
// trusted to be terminated).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace reflex {

/// Round up to a multiple of 64 (a cache line: every block of a layout starts on one).
constexpr std::size_t align64(std::size_t n) noexcept { return (n + 63) / 64 * 64; }

/// [rt-safe] Copy a name into a fixed char field, truncated and NUL-padded.
template <std::size_t N>
void copy_name(char (&dst)[N], std::string_view s) noexcept {
  std::size_t i = 0;
  for (; i + 1 < N && i < s.size(); ++i) dst[i] = s[i];
  for (; i < N; ++i) dst[i] = '\0';
}

/// [non-rt] A fixed char field as a string, stopping at N even without a NUL.
template <std::size_t N>
std::string read_name(const char (&src)[N]) {
  std::size_t n = 0;
  while (n < N && src[n] != '\0') ++n;
  return std::string(src, n);
}

}  // namespace reflex
