// YMP lookup-table compilation and row classification.
#include "linux_side/vision/ymp.hpp"

#include <algorithm>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace reflex::vision {

bool colour_class_from_name(std::string_view name, ColourClass& out) noexcept {
  for (int i = 0; i < kColourClassCount; ++i) {
    if (kColourClassNames[static_cast<std::size_t>(i)] == name) {
      out = static_cast<ColourClass>(i);
      return true;
    }
  }
  return false;
}

ColourTable::ColourTable() noexcept = default;

void ColourTable::add(ColourClass c, const YmpRange& r) noexcept {
  ranges_[static_cast<unsigned>(c)] = r;
  defined_ = static_cast<ClassMask>(defined_ | bit(c));
  rebuild();
}

void ColourTable::set_ranges(ColourRange calibrated, ColourRange frames) noexcept {
  calibrated_ = calibrated;
  frames_ = frames;
  rebuild();
}

void ColourTable::rebuild() noexcept {
  y_mask_.fill(0);
  uv_mask_.fill(0);
  // M and P per (U, V) once (of the frame code mapped to the calibration's range); then every
  // defined class tests its region.
  for (int u = 0; u < 256; ++u) {
    const std::uint8_t uc = capture::convert_c(static_cast<std::uint8_t>(u), frames_, calibrated_);
    for (int v = 0; v < 256; ++v) {
      const Ymp q = to_ymp(0, uc, capture::convert_c(static_cast<std::uint8_t>(v), frames_, calibrated_));
      ClassMask m = 0;
      for (int c = 0; c < kColourClassCount; ++c) {
        if ((defined_ >> c) & 1u) {
          if (ranges_[static_cast<std::size_t>(c)].contains_mp(q.m, q.p)) m = static_cast<ClassMask>(m | (1u << c));
        }
      }
      uv_mask_[static_cast<std::size_t>((u << 8) | v)] = m;
    }
  }
  for (int yv = 0; yv < 256; ++yv) {
    ClassMask m = 0;
    const double yc = capture::convert_y(static_cast<std::uint8_t>(yv), frames_, calibrated_);
    for (int c = 0; c < kColourClassCount; ++c) {
      if (((defined_ >> c) & 1u) && ranges_[static_cast<std::size_t>(c)].contains_y(yc)) m = static_cast<ClassMask>(m | (1u << c));
    }
    y_mask_[static_cast<std::size_t>(yv)] = m;
  }
}

ClassBits::ClassBits(const ColourTable& t, ColourClass c) noexcept {
  const ClassMask b = bit(c);
  for (int yv = 0; yv < 256; ++yv) y_[static_cast<std::size_t>(yv)] = (t.y(static_cast<std::uint8_t>(yv)) & b) ? 1 : 0;
  for (unsigned i = 0; i < 65536; ++i)
    if (t.uv(static_cast<std::uint8_t>(i >> 8), static_cast<std::uint8_t>(i & 255u)) & b) {
      uv_[i >> 6] |= std::uint64_t{1} << (i & 63u);
      const auto u = static_cast<std::uint8_t>(i >> 8), v = static_cast<std::uint8_t>(i & 255u);
      lo_[1] = std::min(lo_[1], u), hi_[1] = std::max(hi_[1], u), lo_[3] = std::min(lo_[3], v), hi_[3] = std::max(hi_[3], v);
    }
}

bool ClassBits::candidates(const std::uint8_t* a, const std::uint8_t* b, int pairs, std::uint64_t* bits) const noexcept {
  const int words = (pairs + 63) / 64;
  for (int k = 0; k < words; ++k) bits[k] = 0;
  std::uint64_t any = 0;
  int p = 0;
#if defined(__SSE2__)
  std::uint32_t lw, hw;
  std::memcpy(&lw, lo_.data(), 4);
  std::memcpy(&hw, hi_.data(), 4);
  const __m128i lo = _mm_set1_epi32(static_cast<int>(lw)), hi = _mm_set1_epi32(static_cast<int>(hw));
  // A word of bits is gathered in a register (a store per chunk would chain the loop through memory).
  for (std::uint64_t word = 0; p + 4 <= pairs; p += 4) {
    const __m128i x = _mm_avg_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a + 4 * p)),
                                   _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + 4 * p)));
    const __m128i in = _mm_and_si128(_mm_cmpeq_epi8(_mm_max_epu8(x, lo), x), _mm_cmpeq_epi8(_mm_min_epu8(x, hi), x));
    // Byte 3 of each pair (its V) and-ed with byte 1 (its U): the sign bit of each 32-bit lane.
    word |= static_cast<std::uint64_t>(_mm_movemask_ps(_mm_castsi128_ps(_mm_and_si128(in, _mm_slli_epi32(in, 16))))) << (p & 63);
    if ((p & 63) == 60 || p + 8 > pairs) {
      bits[p >> 6] = word;
      any |= word;
      word = 0;
    }
  }
#endif
  for (; p < pairs; ++p) {
    const std::uint8_t* q = a + 4 * p;
    const std::uint8_t* r = b + 4 * p;
    const auto u = static_cast<unsigned>((q[1] + r[1] + 1) >> 1), v = static_cast<unsigned>((q[3] + r[3] + 1) >> 1);
    const std::uint64_t in = u >= lo_[1] && u <= hi_[1] && v >= lo_[3] && v <= hi_[3];
    bits[p >> 6] |= in << (p & 63);
    any |= in;
  }
  return any != 0;
}

void ColourTable::classify_yuyv_row(const std::uint8_t* p, int width, ClassMask* out) const noexcept {
  const ClassMask* ym = y_mask_.data();
  const ClassMask* uvm = uv_mask_.data();
  const int pairs = width / 2;
  for (int i = 0; i < pairs; ++i) {
    std::uint32_t w;
    std::memcpy(&w, p + 4 * i, 4);  // Y0 U Y1 V, little-endian
    const ClassMask uv = uvm[((w >> 0) & 0xff00u) | (w >> 24)];
    out[2 * i] = static_cast<ClassMask>(ym[w & 0xffu] & uv);
    out[2 * i + 1] = static_cast<ClassMask>(ym[(w >> 16) & 0xffu] & uv);
  }
}

}  // namespace reflex::vision
