// What every tracker and scan returns: found or not, image position and size, ground position in
// metres, confidence, cost (pixels visited), and the frame it came from. All types here are
// trivially copyable and fixed-size, so they can be written into shared memory (RTDB) as they are.
#pragma once

#include <cstdint>
#include <type_traits>

#include "shared/clock.hpp"

namespace reflex::vision {

/// Which frame a result describes (copied from the capture's FrameMeta).
struct FrameInfo {
  std::uint64_t sequence = 0;
  TimePoint capture_time{};
};

/// Ground position relative to the robot: x forward, y to the left, metres.
struct GroundPos {
  float x = 0, y = 0;
};

/// Image -> ground mapping of one camera (front: ground plane from the camera pose; omni: radial
/// distance map). Implementations are immutable after init. [rt-safe] to_ground.
class ImageToGround {
 public:
  virtual ~ImageToGround() = default;
  /// [rt-safe] Where the ray through image pixel (u, v) (pixel centres at integer coordinates)
  /// meets the horizontal plane `height_m` above the floor (0: the floor; a ball's centre: its
  /// radius). False if it does not (above the horizon, outside the lens' circle, ...).
  virtual bool to_ground(float u, float v, float height_m, GroundPos& out) const noexcept = 0;
};

/// Why a tracker did not run. Small enum: RT paths return it without allocating.
enum class TrackError : std::uint8_t { ok, bad_frame, bad_format, wrong_size, truncated };
const char* to_string(TrackError e) noexcept;

struct ObjectResult {
  bool found = false;
  bool on_ground = false;     // ground position valid (geometry given and the point maps)
  std::uint16_t reserved0 = 0;
  float u = 0, v = 0;         // image position (pixels): centroid, or for the ball its centre
  std::int32_t bx = 0, by = 0, bw = 0, bh = 0;  // bounding box (pixels)
  std::uint32_t area = 0;     // region size (pixels)
  GroundPos ground{};       // metres, robot frame
  float distance_m = 0;       // |ground|
  float confidence = 0;       // 0..1
  std::uint32_t pixels_visited = 0;  // cost: pixels read by the search (candidates + region)
  std::uint32_t regions_rejected = 0;  // candidate regions grown and refused by validation
  FrameInfo frame{};
};
static_assert(std::is_trivially_copyable_v<ObjectResult>);

}  // namespace reflex::vision
