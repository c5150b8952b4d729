// Text helpers for configuration messages: bytes shown safely, UTF-8 checked. Internal to
// linux_side/rtdb (the rtdb.conf and table parsers, the tool).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace reflex::rtdb {

// Printable for a message: ASCII as is, every other byte as \xNN.
inline std::string printable(std::string_view s) {
  std::string o;
  for (unsigned char c : s) {
    if (c >= 0x20 && c < 0x7f) {
      o += static_cast<char>(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      o += b;
    }
  }
  return o;
}

// The words of a line: split at spaces, tabs and carriage returns (rtdb_user.h tables, pman.conf).
inline std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> w;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > b) w.push_back(s.substr(b, i - b));
  }
  return w;
}

// Offset of the first byte that breaks UTF-8 (RFC 3629: no overlong forms, no surrogates), or npos.
inline std::size_t first_bad_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
    if (c < 0x80) n = 0;
    else if (c >= 0xc2 && c <= 0xdf) n = 1;
    else if (c >= 0xe0 && c <= 0xef) { n = 2; if (c == 0xe0) lo = 0xa0; if (c == 0xed) hi = 0x9f; }
    else if (c >= 0xf0 && c <= 0xf4) { n = 3; if (c == 0xf0) lo = 0x90; if (c == 0xf4) hi = 0x8f; }
    else return i;
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return i;
      const auto d = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (d < lo || d > hi) : (d & 0xc0) != 0x80) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

}  // namespace reflex::rtdb
