// FrameSource: where a capture process ("ReadXC") gets its frames — the synthetic field, a raw
// recording, a video file (OpenCV) or a V4L2 camera. One interface so the capture loop, the
// monolithic baseline and the tests drive every source the same way.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "linux_side/vision/image.hpp"
#include "shared/clock.hpp"
#include "shared/error.hpp"

namespace reflex::capture {

struct FrameFormat {
  int width = 320;
  int height = 240;
  vision::PixelFormat format = vision::PixelFormat::yuyv;
  double fps = 20.0;
  std::size_t bytes() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * vision::bytes_per_pixel(format);
  }
};

struct FrameMeta {
  std::uint64_t sequence = 0;        // source's own frame counter (driver sequence for V4L2)
  TimePoint capture_time{};          // when the frame was exposed/dequeued, on reflex::Clock
  std::uint32_t dropped_before = 0;  // frames the source lost just before this one (sequence gaps)
  std::uint32_t bytes_used = 0;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// [non-rt] What the source delivers (after negotiation, for V4L2: what the driver granted).
  virtual FrameFormat format() const = 0;
  /// [non-rt] Start streaming.
  virtual Result<void> start() = 0;
  /// [non-rt] Copy the next frame into `dst` (>= format().bytes()). Blocks at most `timeout`
  /// for self-paced sources; others return at once (the capture loop paces them).
  virtual Result<FrameMeta> next(std::span<std::uint8_t> dst, Duration timeout) = 0;
  /// [non-rt] Stop streaming; start() may follow.
  virtual void stop() = 0;
  /// True if the source itself delivers frames at its rate (a camera), false if the capture loop
  /// must pace it at format().fps (synthetic field, recordings, video files).
  virtual bool self_paced() const = 0;
  /// [non-rt] For logs: "synthetic front 320x240 seed 7", "/dev/video0 (uvcvideo) 320x240@20".
  virtual std::string describe() const = 0;
};

}  // namespace reflex::capture
