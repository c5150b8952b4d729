// YMP lookup-table compilation and row classification.
#include "linux_side/vision/ymp.hpp"

#include <cstring>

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
