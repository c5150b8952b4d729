// Frame sources of the capture process ("ReadXC") beyond the camera driver: the synthetic field
// (default; deterministic for a seed), a raw recording (YUYV frames + timestamps, as --record
// writes them) and any video file OpenCV can read (converted to YUYV at the camera's size).
// All are paced by the capture loop (self_paced() == false). V4L2 cameras are the capture
// library's (linux_side/capture); without it the source reports a clear error.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "linux_side/capture/frame_source.hpp"
#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/sim/truth.hpp"
#include "shared/error.hpp"

namespace reflex::pipeline {

/// [init-only] The source configured for camera `camera` of cfg.
Result<std::unique_ptr<capture::FrameSource>> make_source(const RobotConfig& cfg, int camera);

/// The truth of the frame a synthetic source rendered last; nullptr for any other source.
const sim::FrameTruth* synthetic_truth(const capture::FrameSource& src) noexcept;

/// [init-only] What a `source: v4l2` camera asks of its driver: device, size, rate, controls.
capture::V4l2Config v4l2_config(const CameraConfig& c);

/// Writes a raw recording of one camera: DIR/<camera>.yuyv (frames back to back) and
/// DIR/<camera>.index ("reflex-raw 1 W H FOURCC FPS" then "sequence capture_ns" per frame).
class RawRecorder {
 public:
  static Result<std::unique_ptr<RawRecorder>> create(const std::string& dir, const std::string& camera,
                                                     const capture::FrameFormat& f);
  ~RawRecorder();
  /// [non-rt] Append one frame.
  Result<void> write(const std::uint8_t* data, std::size_t bytes, std::uint64_t seq, TimePoint t);

 private:
  RawRecorder() = default;
  std::FILE* frames_ = nullptr;
  std::FILE* index_ = nullptr;
};

}  // namespace reflex::pipeline
