// What every tracker and scan returns: found or not, image position and size, ground position in
// metres, confidence, cost (pixels visited), and the frame it came from. All types here are
// trivially copyable and fixed-size, so they can be written into shared memory (RTDB) as they are.
#pragma once

#include <cstdint>
#include <type_traits>

#include "linux_side/geometry/ground_pos.hpp"
#include "shared/clock.hpp"

namespace reflex::vision {

/// Which frame a result describes (copied from the capture's FrameMeta).
struct FrameInfo {
  std::uint64_t sequence = 0;
  TimePoint capture_time{};
};

/// Ground position relative to the robot: x forward, y left, metres (geometry's type: the ground
/// model produces it).
using GroundPos = geometry::GroundPos;

/// Why a tracker did not run. Small enum: RT paths return it without allocating.
enum class TrackError : std::uint8_t { ok, bad_frame, bad_format, wrong_size, truncated };
const char* to_string(TrackError e) noexcept;

struct ObjectResult {
  bool found = false;
  bool on_ground = false;     // ground position valid (geometry given and the point maps)
  std::uint16_t flags = 0;    // tracker-specific conditions (ball: kBallBudgetHit, ...)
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
