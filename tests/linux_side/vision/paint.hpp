// Test helpers: paint small synthetic YUYV scenes (flat colours, discs, rectangles, lines).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/image.hpp"

namespace reflex::vision::test {

struct Yuv {
  std::uint8_t y, u, v;
};
// The palette config/colours.yaml is calibrated for (RGB -> YUV, BT.601).
inline constexpr Yuv kField{99, 99, 77}, kLine{240, 128, 128}, kBall{141, 59, 228}, kBlue{67, 193, 96},
    kYellow{194, 42, 159}, kBlack{20, 128, 128}, kGrey{128, 128, 128};

// The colour table of the default config (config/colours.yaml), compiled once per binary.
inline const ColourTable& default_table() {
  static const ColourTable t = compile(default_colour_config());
  return t;
}

// A full-resolution YUV scene; yuyv() subsamples chroma per pixel pair (average), as a camera does.
struct Scene {
  int width, height;
  std::vector<Yuv> px;
  Image img;
  Scene(int w, int h, Yuv c) : width(w), height(h), px(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), c) {}
  Image yuyv() const {
    Image im(width, height, PixelFormat::yuyv);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; x += 2) {
        const Yuv a = px[std::size_t(y * width + x)], b = px[std::size_t(y * width + x + 1)];
        std::uint8_t* q = im.row(y) + x * 2;
        q[0] = a.y;
        q[1] = std::uint8_t((a.u + b.u + 1) / 2);
        q[2] = b.y;
        q[3] = std::uint8_t((a.v + b.v + 1) / 2);
      }
    return im;
  }
  /// The YUYV view of the scene as it is now (valid until the next view()).
  ImageView view() {
    img = yuyv();
    return img.view();
  }
};

inline void put(Scene& im, int x, int y, Yuv c) {
  if (x < 0 || y < 0 || x >= im.width || y >= im.height) return;
  im.px[std::size_t(y * im.width + x)] = c;
}
inline Scene filled(int w, int h, Yuv c) { return Scene(w, h, c); }
inline void disc(Scene& im, double cx, double cy, double r, Yuv c) {
  for (int y = static_cast<int>(cy - r - 1); y <= static_cast<int>(cy + r + 1); ++y)
    for (int x = static_cast<int>(cx - r - 1); x <= static_cast<int>(cx + r + 1); ++x)
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) put(im, x, y, c);
}
inline void rect(Scene& im, int x0, int y0, int x1, int y1, Yuv c) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) put(im, x, y, c);
}
// A thick line segment.
inline void segment(Scene& im, double x0, double y0, double x1, double y1, double half_width, Yuv c) {
  const double dx = x1 - x0, dy = y1 - y0, L2 = dx * dx + dy * dy;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      double t = ((x - x0) * dx + (y - y0) * dy) / L2;
      t = t < 0 ? 0 : t > 1 ? 1 : t;
      const double ex = x0 + t * dx - x, ey = y0 + t * dy - y;
      if (ex * ex + ey * ey <= half_width * half_width) put(im, x, y, c);
    }
}

}  // namespace reflex::vision::test
