// The one image-to-ground model of a camera: built once from a CameraModel (per-pixel unit rays for
// the perspective camera, per-pixel floor points for the omni camera, in node tables), then answers
// image -> ground (any height), ground -> image and "how large is a ball here" with table reads and
// a few flops — no OpenCV call, no allocation: [rt-safe]. The robot's trackers, the simulator's
// renderers and the evaluator all use this class; immutable after create(), so threads may share it.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "linux_side/geometry/camera_model.hpp"
#include "linux_side/geometry/ground_pos.hpp"
#include "shared/error.hpp"

namespace reflex::geometry {

/// A unit direction in the robot frame (x forward, y left, z up).
struct RayF {
  float x = 0, y = 0, z = 0;
};

class GroundModel {
 public:
  /// Tables hold at most this many nodes; larger images get one node every `stride()` pixels
  /// (bilinear in between). Up to 1600x1200 every pixel is a node.
  static constexpr std::size_t kMaxNodes = 2u << 20;

  /// [init-only] Tables of `model` at the model's resolution. Errors name the camera.
  static Result<GroundModel> create(const CameraModel& model);

  const CameraModel& camera() const noexcept { return model_; }
  CameraKind kind() const noexcept { return model_.kind(); }
  int width() const noexcept { return w_; }
  int height() const noexcept { return h_; }
  /// Pixels between table nodes (1: a node per pixel).
  int stride() const noexcept { return s_; }

  /// [rt-safe] Where the ray through image point (u, v) (pixel centres at integers, u in
  /// [-0.5, width-0.5)) meets the horizontal plane `height_m` above the floor. Perspective: along
  /// the interpolated ray from the optical centre; false at or above that plane's horizon. Omni:
  /// the radial map's floor point (height ignored: the map already gives where what is seen
  /// stands); false beyond the map.
  bool to_ground(float u, float v, float height_m, GroundPos& out) const noexcept;
  /// [rt-safe] Perspective: the unit ray through (u, v), from camera_position(); false for omni.
  bool ray(float u, float v, RayF& out) const noexcept;
  /// [rt-safe] The node ray / floor point at an integer pixel of a stride-1 model (the renderers'
  /// per-pixel access; index = v * width + u). Check stride() == 1 before using these.
  const RayF& ray_node(std::size_t index) const noexcept { return rays_[index]; }
  bool floor_node(std::size_t index, GroundPos& out) const noexcept {
    if (!valid_[index]) return false;
    out = floor_[index];
    return true;
  }
  /// [rt-safe] The optical centre (robot frame).
  Vec3 camera_position() const noexcept { return model_.camera_position(); }
  /// [rt-safe] Image point of a robot-frame point (perspective: lens included; omni: its floor
  /// position through the radial map). nullopt when it does not project.
  std::optional<ImagePoint> to_image(Vec3 p) const noexcept { return model_.point_to_image(p); }
  /// [rt-safe] Image radius (pixels) of a sphere of `radius_m` resting on the floor whose centre
  /// is seen at (u, v); 0 where no such sphere can be seen (above the horizon, beyond the map).
  float sphere_radius_px(float u, float v, float radius_m) const noexcept;

 private:
  explicit GroundModel(CameraModel m) : model_(std::move(m)) {}
  // Bilinear weights of (u, v) in node space; false outside the image.
  bool cell(float u, float v, std::size_t& i00, float& fx, float& fy) const noexcept;

  CameraModel model_;
  int w_ = 0, h_ = 0, s_ = 1;
  int nx_ = 0, ny_ = 0;                 // nodes per row / column (the last ones may lie outside the image)
  std::vector<RayF> rays_;              // perspective
  std::vector<GroundPos> floor_;        // both kinds (perspective: floor point of the ray, if any)
  std::vector<std::uint8_t> valid_;     // floor_ valid
};

}  // namespace reflex::geometry
