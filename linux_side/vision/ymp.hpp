// YMP colour space (the paper's section 3) and the colour lookup table: Y as in YUV, M = modulus and
// P = phase of (U-128, V-128). A compiled ColourTable classifies a YUYV pixel into a class bit mask
// with two table reads; it is immutable after build, so any number of threads may share it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "linux_side/capture/colour_range.hpp"

namespace reflex::vision {

using capture::ColourRange;

/// The colour classes the trackers know (at most 8: a class mask is one byte). Config files name
/// them by these lower-case names; any other name is an error.
enum class ColourClass : std::uint8_t { ball, field, line, blue, yellow, obstacle, cyan, magenta };
inline constexpr int kColourClassCount = 8;
using ClassMask = std::uint8_t;

constexpr ClassMask bit(ColourClass c) noexcept { return static_cast<ClassMask>(1u << static_cast<unsigned>(c)); }
inline constexpr std::array<std::string_view, kColourClassCount> kColourClassNames = {
    "ball", "field", "line", "blue", "yellow", "obstacle", "cyan", "magenta"};
constexpr std::string_view to_string(ColourClass c) noexcept { return kColourClassNames[static_cast<unsigned>(c)]; }
/// [rt-safe] Class by name; false if the name is not one of kColourClassNames.
bool colour_class_from_name(std::string_view name, ColourClass& out) noexcept;

/// A point of YMP space. m in [0, ~181.02], p in degrees [0, 360).
struct Ymp {
  double y = 0, m = 0, p = 0;
};

/// [rt-safe] The YMP coordinates of a YUV triple (the definition; the table is compiled from it).
inline Ymp to_ymp(std::uint8_t y, std::uint8_t u, std::uint8_t v) noexcept {
  const double du = static_cast<double>(u) - 128.0, dv = static_cast<double>(v) - 128.0;
  double p = std::atan2(dv, du) * (180.0 / 3.14159265358979323846);
  if (p < 0) p += 360.0;
  if (p >= 360.0) p -= 360.0;
  return Ymp{static_cast<double>(y), std::sqrt(du * du + dv * dv), p};
}

/// One class's region of YMP space: a Y range, an M range and a P range (degrees). Phase ranges
/// wrap: p_from > p_to means [p_from, 360) U [0, p_to]. Bounds are inclusive.
struct YmpRange {
  double y_min = 0, y_max = 255;
  double m_min = 0, m_max = 256;
  double p_from = 0, p_to = 360;
  bool contains_y(double y) const noexcept { return y >= y_min && y <= y_max; }
  bool contains_mp(double m, double p) const noexcept {
    if (m < m_min || m > m_max) return false;
    if (p_from <= p_to) return p >= p_from && p <= p_to;
    return p >= p_from || p <= p_to;
  }
};

/// The compiled lookup table.
///
/// Layout choice: a class's region is a product (Y range) x (region of the UV plane), because M
/// and P depend on U and V only. So the class mask of (Y, U, V) is exactly
///   y_mask[Y] & uv_mask[U][V]
/// — two reads from a 256-byte and a 64 KiB table (fits L2, the hot part stays in L1), at full
/// 8-bit resolution with no quantisation. A 64x64x64 table (256 KiB) would lose the low 2 bits of
/// every channel, and 32x256x256 (2 MiB) would thrash the cache. In YUYV two pixels share U and V,
/// so a pixel pair costs three reads.
/// The mean colour of two YUYV pixel pairs a and b (four Y and two UV samples: half the sensor
/// noise of one pixel); a == b: the pair's own mean. Rounded to nearest.
struct PairMean {
  std::uint8_t y, u, v;
  PairMean(const std::uint8_t* a, const std::uint8_t* b) noexcept
      : y(static_cast<std::uint8_t>((a[0] + a[2] + b[0] + b[2] + 2) >> 2)), u(static_cast<std::uint8_t>((a[1] + b[1] + 1) >> 1)),
        v(static_cast<std::uint8_t>((a[3] + b[3] + 1) >> 1)) {}
};

class ColourTable {
 public:
  ColourTable() noexcept;  // empty: every pixel classifies as 0 (no class)

  /// [init-only] Add a class region (OR-ed into the table).
  void add(ColourClass c, const YmpRange& r) noexcept;
  /// [init-only] Regions are given in the calibration's colour range `calibrated`; the frames to
  /// classify come in `frames`: the table maps each frame code to the calibration's range first
  /// (a conversion baked into the table, so classifying costs the same). Default: both studio.
  void set_ranges(ColourRange calibrated, ColourRange frames) noexcept;
  /// [init-only] The class the ball tracker searches (ball; yellow for a yellow FIFA ball).
  void set_ball_class(ColourClass c) noexcept { ball_class_ = c; }
  ColourClass ball_class() const noexcept { return ball_class_; }
  /// A class's region (in the calibration's range); nullptr if the class is not defined.
  const YmpRange* region(ColourClass c) const noexcept {
    return ((defined_ >> static_cast<unsigned>(c)) & 1u) ? &ranges_[static_cast<unsigned>(c)] : nullptr;
  }
  /// [rt-safe] The modulus M of a frame's (U, V), in the calibration's range (what region() is in).
  float modulus(std::uint8_t u, std::uint8_t v) const noexcept {
    const float du = static_cast<float>(capture::convert_c(u, frames_, calibrated_)) - 128.f;
    const float dv = static_cast<float>(capture::convert_c(v, frames_, calibrated_)) - 128.f;
    return std::sqrt(du * du + dv * dv);
  }
  ColourRange frame_range() const noexcept { return frames_; }
  ColourRange calibration_range() const noexcept { return calibrated_; }

  /// [rt-safe] The class mask of one YUV triple.
  ClassMask classify(std::uint8_t y, std::uint8_t u, std::uint8_t v) const noexcept {
    return static_cast<ClassMask>(y_mask_[y] & uv_mask_[(static_cast<unsigned>(u) << 8) | v]);
  }
  /// [rt-safe] The two halves, for code that reuses a pair's UV (YUYV).
  ClassMask uv(std::uint8_t u, std::uint8_t v) const noexcept { return uv_mask_[(static_cast<unsigned>(u) << 8) | v]; }
  ClassMask y(std::uint8_t yv) const noexcept { return y_mask_[yv]; }

  /// [rt-safe] The class mask of pixel x of a YUYV row (the pair's U and V, the pixel's Y).
  ClassMask at(const std::uint8_t* yuyv_row, int x) const noexcept {
    const std::uint8_t* pair = yuyv_row + (static_cast<unsigned>(x) >> 1) * 4;
    return static_cast<ClassMask>(y_mask_[pair[(x & 1) * 2]] & uv_mask_[(static_cast<unsigned>(pair[1]) << 8) | pair[3]]);
  }
  /// [rt-safe] The class mask of the mean colour of two YUYV pixel pairs `a` and `b` (four Y and
  /// two UV samples: half the sensor noise of one pixel). a == b: the pair's mean.
  ClassMask mean_of_pairs(const std::uint8_t* a, const std::uint8_t* b) const noexcept {
    const PairMean m(a, b);
    return classify(m.y, m.u, m.v);
  }
  /// The UV table's cache lines (64 entries each: one U, 64 consecutive V), for a search that asks
  /// for the lines it will read ahead of their use: line k holds the entries (U << 8 | V) of
  /// [64 k, 64 k + 64). [rt-safe] uv_line(k) is its first entry, k < kUvLines.
  static constexpr unsigned kUvLines = 65536 / 64;
  const ClassMask* uv_line(unsigned k) const noexcept { return uv_mask_.data() + (k % kUvLines) * 64; }
  const ClassMask* y_table() const noexcept { return y_mask_.data(); }
  /// [rt-safe] Classify a run of YUYV pixels (width even) into one mask byte per pixel.
  void classify_yuyv_row(const std::uint8_t* yuyv, int width, ClassMask* out) const noexcept;

  /// Classes that have at least one region.
  ClassMask defined() const noexcept { return defined_; }
  /// [init-only] Adds `r` on the highest class the calibration leaves undefined (a tracker's own
  /// copy of the table holding colours of its own) and returns that class's bit; 0 if every class
  /// is defined (nothing is added).
  ClassMask add_on_free_class(const YmpRange& r) noexcept {
    for (int c = kColourClassCount - 1; c >= 0; --c)
      if (!((defined_ >> c) & 1u)) {
        add(static_cast<ColourClass>(c), r);
        return static_cast<ClassMask>(1u << c);
      }
    return 0;
  }

 private:
  alignas(64) std::array<ClassMask, 256> y_mask_{};
  alignas(64) std::array<ClassMask, 65536> uv_mask_{};
  // y_mask_ holds, per Y, the bits of the classes whose Y range contains it; uv_mask_ the bits of
  // the classes whose MP region contains (U, V). With several regions for one class the product
  // form would not be exact, so add() keeps one region per class (a later add() replaces it).
  std::array<YmpRange, kColourClassCount> ranges_{};
  ClassMask defined_ = 0;
  ColourClass ball_class_ = ColourClass::ball;
  ColourRange calibrated_ = ColourRange::studio, frames_ = ColourRange::studio;
  void rebuild() noexcept;
};

/// One class of a compiled ColourTable as bits: whether (Y, U, V) is in the class, in 8 KiB for the
/// UV plane instead of the table's 64 KiB. A scan that only asks "this class or not?" over a frame
/// of varied colours then touches an eighth of the table's cache lines (a frame arrives after other
/// work has pushed the table out of the cache), with the same answers: the class's bit in
/// y(Y) & uv(U, V), exactly.
class ClassBits {
 public:
  ClassBits() noexcept = default;  // empty: nothing is in the class
  /// [init-only] Copies class c of table t.
  ClassBits(const ColourTable& t, ColourClass c) noexcept;
  /// [rt-safe] Whether (y, u, v) classifies as the class.
  bool test(std::uint8_t y, std::uint8_t u, std::uint8_t v) const noexcept {
    const unsigned i = (static_cast<unsigned>(u) << 8) | v;
    return ((y_[y] & (uv_[i >> 6] >> (i & 63u))) & 1u) != 0;
  }
  /// [rt-safe] The same for the mean colour of YUYV pixel pairs a and b (ColourTable::mean_of_pairs).
  bool test_mean_of_pairs(const std::uint8_t* a, const std::uint8_t* b) const noexcept {
    const PairMean m(a, b);
    return test(m.y, m.u, m.v);
  }
  /// [rt-safe] Which of the `pairs` YUYV pixel pairs from `a` (each averaged with the pair below it
  /// in `b` as test_mean_of_pairs() does; b == a: the pairs themselves) may be in the class: bit i
  /// of `bits` (ceil(pairs / 64) words, overwritten) is set where pair i's U and V lie in the class's
  /// UV bounding box, a necessary condition. 16 bytes at a time (SSE2), so most of a row is ruled
  /// out without a lookup per pixel. Returns whether any bit is set.
  bool candidates(const std::uint8_t* a, const std::uint8_t* b, int pairs, std::uint64_t* bits) const noexcept;

 private:
  alignas(64) std::array<std::uint8_t, 256> y_{};       // 1 where Y is in the class's Y range
  alignas(64) std::array<std::uint64_t, 1024> uv_{};    // bit (U << 8 | V)
  // The UV bounding box as YUYV byte bounds {0, U lo, 0, V lo} and {255, U hi, 255, V hi}
  // (lo > hi: the class is empty).
  std::array<std::uint8_t, 4> lo_{0, 255, 0, 255}, hi_{255, 0, 255, 0};
};

}  // namespace reflex::vision
