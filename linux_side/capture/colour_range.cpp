// Colour-range conversions (BT.601, studio and full range). Written out instead of cv::cvtColor:
// OpenCV's BGR->YUV code is full-range analogue YUV and its YUV->BGR codes assume studio range,
// and neither says so; here the range is a parameter.
#include "linux_side/capture/colour_range.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::capture {
namespace {

std::uint8_t clip(double v) noexcept { return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

std::optional<ColourRange> colour_range_from_name(std::string_view n) noexcept {
  if (n == "studio" || n == "limited") return ColourRange::studio;
  if (n == "full") return ColourRange::full;
  return std::nullopt;
}

std::uint8_t convert_y(std::uint8_t y, ColourRange from, ColourRange to) noexcept {
  if (from == to) return y;
  if (from == ColourRange::studio) return clip((static_cast<double>(y) - 16.0) * (255.0 / 219.0));
  return clip(16.0 + static_cast<double>(y) * (219.0 / 255.0));
}

std::uint8_t convert_c(std::uint8_t c, ColourRange from, ColourRange to) noexcept {
  if (from == to) return c;
  if (from == ColourRange::studio) return clip(128.0 + (static_cast<double>(c) - 128.0) * (255.0 / 224.0));
  return clip(128.0 + (static_cast<double>(c) - 128.0) * (224.0 / 255.0));
}

Yuv8 convert(Yuv8 c, ColourRange from, ColourRange to) noexcept {
  return Yuv8{convert_y(c.y, from, to), convert_c(c.u, from, to), convert_c(c.v, from, to)};
}

Yuv8 rgb_to_yuv(double r, double g, double b, ColourRange range) noexcept {
  // Kr = 0.299, Kb = 0.114.
  const double y = 0.299 * r + 0.587 * g + 0.114 * b;  // 0..255
  const double pb = (b - y) / 1.772, pr = (r - y) / 1.402;  // -127.5..127.5
  if (range == ColourRange::full) return Yuv8{clip(y), clip(128.0 + pb), clip(128.0 + pr)};
  return Yuv8{clip(16.0 + y * (219.0 / 255.0)), clip(128.0 + pb * (224.0 / 255.0)), clip(128.0 + pr * (224.0 / 255.0))};
}

void yuv_to_rgb(Yuv8 c, ColourRange range, double& r, double& g, double& b) noexcept {
  double y = c.y, pb = c.u - 128.0, pr = c.v - 128.0;
  if (range == ColourRange::studio) {
    y = (y - 16.0) * (255.0 / 219.0);
    pb *= 255.0 / 224.0;
    pr *= 255.0 / 224.0;
  }
  r = std::clamp(y + 1.402 * pr, 0.0, 255.0);
  g = std::clamp(y - 0.344136 * pb - 0.714136 * pr, 0.0, 255.0);
  b = std::clamp(y + 1.772 * pb, 0.0, 255.0);
}

bool bgr_to_yuyv(const cv::Mat& bgr, ColourRange range, std::span<std::uint8_t> dst) noexcept {
  if (bgr.type() != CV_8UC3 || bgr.cols % 2 != 0 || bgr.cols <= 0 || bgr.rows <= 0) return false;
  const auto row = static_cast<std::size_t>(bgr.cols) * 2;
  if (dst.size() < row * static_cast<std::size_t>(bgr.rows)) return false;
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* s = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* d = dst.data() + static_cast<std::size_t>(y) * row;
    for (int x = 0; x < bgr.cols; x += 2, s += 6, d += 4) {
      const Yuv8 a = rgb_to_yuv(s[2], s[1], s[0], range), b = rgb_to_yuv(s[5], s[4], s[3], range);
      d[0] = a.y;
      d[1] = static_cast<std::uint8_t>((a.u + b.u + 1) / 2);
      d[2] = b.y;
      d[3] = static_cast<std::uint8_t>((a.v + b.v + 1) / 2);
    }
  }
  return true;
}

cv::Mat yuyv_to_bgr(const std::uint8_t* yuyv, int width, int height, std::size_t stride, ColourRange range) {
  cv::Mat out(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* s = yuyv + static_cast<std::size_t>(y) * stride;
    auto* d = out.ptr<std::uint8_t>(y);
    for (int x = 0; x + 1 < width; x += 2, s += 4, d += 6) {
      for (int k = 0; k < 2; ++k) {
        double r, g, b;
        yuv_to_rgb(Yuv8{s[2 * k], s[1], s[3]}, range, r, g, b);
        d[3 * k + 0] = clip(b);
        d[3 * k + 1] = clip(g);
        d[3 * k + 2] = clip(r);
      }
    }
  }
  return out;
}

}  // namespace reflex::capture
