// Image views for the vision code: a non-owning view of one frame's bytes with its geometry and
// pixel format, plus an owning Image for tests and tools. Trackers take an ImageView and check it
// (size, stride, format, buffer length) before reading a single pixel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace reflex::vision {

constexpr std::uint32_t fourcc(char a, char b, char c, char d) noexcept {
  return static_cast<std::uint32_t>(a) | (static_cast<std::uint32_t>(b) << 8) |
         (static_cast<std::uint32_t>(c) << 16) | (static_cast<std::uint32_t>(d) << 24);
}

enum class PixelFormat : std::uint32_t {
  unknown = 0,
  yuyv = fourcc('Y', 'U', 'Y', 'V'),   // YUYV 4:2:2, 2 bytes per pixel: Y0 U Y1 V
  gray8 = fourcc('G', 'R', 'E', 'Y'),
  bgr24 = fourcc('B', 'G', 'R', '3'),
};

constexpr std::size_t bytes_per_pixel(PixelFormat f) noexcept {
  switch (f) {
    case PixelFormat::yuyv: return 2;
    case PixelFormat::gray8: return 1;
    case PixelFormat::bgr24: return 3;
    default: return 0;
  }
}

enum class ImageError : std::uint8_t { ok, empty, bad_format, bad_size, bad_stride, truncated };

const char* to_string(ImageError e) noexcept;

struct ImageView {
  const std::uint8_t* data = nullptr;
  std::size_t size_bytes = 0;   // bytes available at data
  int width = 0;
  int height = 0;
  int stride = 0;               // bytes per row (>= width * bytes_per_pixel)
  PixelFormat format = PixelFormat::unknown;

  /// [rt-safe] Is the view self-consistent (buffer large enough for height rows of stride)?
  ImageError check() const noexcept;
  /// [rt-safe] check() plus the expected format and size.
  ImageError check(PixelFormat f, int w, int h) const noexcept;
  const std::uint8_t* row(int y) const noexcept { return data + static_cast<std::size_t>(y) * static_cast<std::size_t>(stride); }
};

/// Owning image (heap). [non-rt] construction; views are cheap.
struct Image {
  std::vector<std::uint8_t> bytes;
  int width = 0, height = 0, stride = 0;
  PixelFormat format = PixelFormat::unknown;

  Image() = default;
  Image(int w, int h, PixelFormat f)
      : bytes(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * bytes_per_pixel(f)), width(w), height(h),
        stride(w * static_cast<int>(bytes_per_pixel(f))), format(f) {}
  ImageView view() const noexcept { return ImageView{bytes.data(), bytes.size(), width, height, stride, format}; }
  std::uint8_t* row(int y) noexcept { return bytes.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(stride); }
};

inline ImageError ImageView::check() const noexcept {
  if (!data || width <= 0 || height <= 0) return ImageError::empty;
  const auto bpp = bytes_per_pixel(format);
  if (bpp == 0) return ImageError::bad_format;
  if (format == PixelFormat::yuyv && (width % 2) != 0) return ImageError::bad_size;
  if (stride < width * static_cast<int>(bpp)) return ImageError::bad_stride;
  const auto need = static_cast<std::size_t>(stride) * static_cast<std::size_t>(height - 1) +
                    static_cast<std::size_t>(width) * bpp;
  if (size_bytes < need) return ImageError::truncated;
  return ImageError::ok;
}

inline ImageError ImageView::check(PixelFormat f, int w, int h) const noexcept {
  if (format != f) return ImageError::bad_format;
  if (width != w || height != h) return ImageError::bad_size;
  return check();
}

inline const char* to_string(ImageError e) noexcept {
  switch (e) {
    case ImageError::ok: return "ok";
    case ImageError::empty: return "empty image";
    case ImageError::bad_format: return "unsupported or unexpected pixel format";
    case ImageError::bad_size: return "unexpected image size";
    case ImageError::bad_stride: return "row stride shorter than a row";
    case ImageError::truncated: return "buffer shorter than the image";
  }
  return "?";
}

}  // namespace reflex::vision
