// The one colour-range convention of reflex's YUV frames and its conversions. V4L2 cameras deliver
// YUYV in studio range (BT.601 "limited": Y 16..235, U/V 16..240) unless the driver says full range;
// colour calibrations declare the range they were made in; every other path (video files, PNGs,
// display) converts through these functions, never through a hand-picked OpenCV code, so a
// calibration made on a recording transfers to the live camera. All functions are [rt-safe]
// (pure arithmetic) except the cv::Mat helpers, which are [non-rt].
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include <opencv2/core.hpp>

namespace reflex::capture {

enum class ColourRange : std::uint8_t { studio, full };

constexpr std::string_view to_string(ColourRange r) noexcept { return r == ColourRange::full ? "full" : "studio"; }
/// "studio" / "limited" -> studio, "full" -> full; nullopt otherwise.
std::optional<ColourRange> colour_range_from_name(std::string_view name) noexcept;

/// A YUV triple (8-bit codes in some range).
struct Yuv8 {
  std::uint8_t y = 0, u = 128, v = 128;
};

/// [rt-safe] One YUV triple from range `from` to range `to` (identity when equal). Values outside
/// the studio range's nominal span are clipped when going to studio (what a camera can deliver).
Yuv8 convert(Yuv8 c, ColourRange from, ColourRange to) noexcept;
/// [rt-safe] Only the luma / only one chroma channel.
std::uint8_t convert_y(std::uint8_t y, ColourRange from, ColourRange to) noexcept;
std::uint8_t convert_c(std::uint8_t c, ColourRange from, ColourRange to) noexcept;

/// [rt-safe] BT.601 RGB (0..255 per channel) -> YUV codes in `range`.
Yuv8 rgb_to_yuv(double r, double g, double b, ColourRange range) noexcept;
/// [rt-safe] BT.601 YUV codes in `range` -> RGB (0..255, clipped).
void yuv_to_rgb(Yuv8 c, ColourRange range, double& r, double& g, double& b) noexcept;

/// [non-rt] A BGR image (CV_8UC3, even width) -> YUYV 4:2:2 in `range` into dst (rows of
/// 2 * width bytes; U and V averaged over each pixel pair). False if dst is too small or the image
/// is not CV_8UC3 with an even width.
bool bgr_to_yuyv(const cv::Mat& bgr, ColourRange range, std::span<std::uint8_t> dst) noexcept;
/// [non-rt] YUYV 4:2:2 in `range` -> BGR (CV_8UC3), e.g. for display or PNGs.
cv::Mat yuyv_to_bgr(const std::uint8_t* yuyv, int width, int height, std::size_t stride, ColourRange range);

}  // namespace reflex::capture
