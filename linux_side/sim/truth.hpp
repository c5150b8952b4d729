// Ground truth of one synthetic frame: every object of the world (visible or not) with its
// position relative to the robot and, per camera, where it is in the image and how much of it is
// visible; plus sample points of the field lines seen by the omni camera. Plain fixed-capacity
// structs: copying one never allocates.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "linux_side/geometry/camera_model.hpp"
#include "shared/clock.hpp"

namespace reflex::sim {

enum class CameraId : std::uint8_t { front = 0, omni = 1 };
inline constexpr int kCameraCount = 2;
constexpr const char* to_string(CameraId c) noexcept { return c == CameraId::front ? "front" : "omni"; }

enum class ObjectKind : std::uint8_t { ball, blue_goal, yellow_goal, blue_post, yellow_post, robot };
constexpr const char* to_string(ObjectKind k) noexcept {
  switch (k) {
    case ObjectKind::ball: return "ball";
    case ObjectKind::blue_goal: return "blue_goal";
    case ObjectKind::yellow_goal: return "yellow_goal";
    case ObjectKind::blue_post: return "blue_post";
    case ObjectKind::yellow_post: return "yellow_post";
    case ObjectKind::robot: return "robot";
  }
  return "?";
}

/// Field line types (what the Line process classifies).
enum class LineType : std::uint8_t { side, goal, centre, circle, area, corner_arc };
constexpr const char* to_string(LineType t) noexcept {
  switch (t) {
    case LineType::side: return "side";
    case LineType::goal: return "goal";
    case LineType::centre: return "centre";
    case LineType::circle: return "circle";
    case LineType::area: return "area";
    case LineType::corner_arc: return "corner_arc";
  }
  return "?";
}

/// Inclusive pixel box; empty when x1 < x0.
struct PixelBox {
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;
  bool empty() const noexcept { return x1 < x0 || y1 < y0; }
  int width() const noexcept { return empty() ? 0 : x1 - x0 + 1; }
  int height() const noexcept { return empty() ? 0 : y1 - y0 + 1; }
};

/// One object as one camera saw it in its last render.
struct CameraTruth {
  bool visible = false;          // at least one pixel of the object is in the image (not occluded)
  bool centre_projects = false;  // `centre` is valid (in front of the camera / within the omni map)
  geometry::ImagePoint centre;   // projection of the object's centre (front: 3-D centre; omni: floor position)
  bool contact_projects = false;
  geometry::ImagePoint contact;  // projection of the floor point under the centre (front camera)
  PixelBox bbox;                 // extent of the object's visible pixels
  int pixels = 0;                // visible pixel count
  int projected_pixels = 0;      // pixels it would cover with nothing in front (== pixels: unoccluded)
  geometry::ImagePoint centroid; // mean of the visible pixels (valid when pixels > 0)
};

struct ObjectTruth {
  ObjectKind kind = ObjectKind::ball;
  int id = 0;                 // index among objects of its kind
  double world_x = 0, world_y = 0;  // field frame (centre spot origin, x towards the yellow goal)
  double x_m = 0, y_m = 0;    // relative to the robot: x forward, y left (ball, posts, robots:
                              // centre; goals: centre of the goal mouth on the goal line)
  double z_m = 0;             // height of the centre above the floor
  double distance_m = 0;      // hypot(x_m, y_m)
  double bearing_rad = 0;     // atan2(y_m, x_m), left positive
  double nearest_m = 0;       // distance to the object's nearest point (obstacles: surface)
  double radius_m = 0;        // ball, posts, robots; goals: half the mouth width
  std::array<CameraTruth, kCameraCount> camera{};
  const CameraTruth& in(CameraId c) const noexcept { return camera[static_cast<int>(c)]; }
};

struct LineSample {
  LineType type = LineType::side;
  double x_m = 0, y_m = 0;        // relative to the robot
  geometry::ImagePoint omni;      // where it is in the omni image (a visible line pixel)
};

struct RobotPose {
  double x = 0, y = 0, heading_rad = 0;  // field frame
  double vx = 0, vy = 0, yaw_rate = 0;
};

inline constexpr int kMaxRobots = 8;
inline constexpr int kMaxObjects = 1 + 2 + 4 + kMaxRobots;
inline constexpr int kMaxLineSamples = 512;

struct FrameTruth {
  std::uint64_t frame = 0;        // number of step() calls so far
  Duration sim_time{};            // simulated time since the start
  RobotPose robot;
  int object_count = 0;
  std::array<ObjectTruth, kMaxObjects> objects{};
  /// Sequence of the frame each camera's part was rendered at (frame value at render time).
  std::array<std::uint64_t, kCameraCount> rendered_frame{};
  int line_sample_count = 0;      // omni camera, from its last render
  std::array<LineSample, kMaxLineSamples> lines{};

  std::span<const ObjectTruth> all() const noexcept { return {objects.data(), static_cast<std::size_t>(object_count)}; }
  const ObjectTruth& ball() const noexcept { return objects[0]; }
  /// The object of `kind` with `id`, or nullptr.
  const ObjectTruth* find(ObjectKind kind, int id = 0) const noexcept {
    for (const auto& o : all())
      if (o.kind == kind && o.id == id) return &o;
    return nullptr;
  }
  std::span<const LineSample> line_samples() const noexcept {
    return {lines.data(), static_cast<std::size_t>(line_sample_count)};
  }
};

}  // namespace reflex::sim
