// The vision assets of a robot config, loaded once per run (the supervisor loads them and its
// forked children inherit them): the compiled colour table and, per camera, the image-to-ground
// model from the camera's calibration. [init-only] to load; lookups are [rt-safe].
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/geometry/camera_model.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::pipeline {

/// vision::ImageToGround over a camera model: per-pixel rays precomputed at init (perspective),
/// or the radial floor table (omni), so to_ground() is a table lookup. [rt-safe] to_ground.
class CameraGround final : public vision::ImageToGround {
 public:
  static Result<std::unique_ptr<CameraGround>> create(const geometry::CameraModel& model);
  bool to_ground(float u, float v, float height_m, vision::GroundPos& out) const noexcept override;

 private:
  CameraGround() = default;
  int w_ = 0, h_ = 0;
  bool perspective_ = false;
  geometry::Vec3 centre_{};
  std::vector<float> rx_, ry_, rz_;       // perspective: ray directions per pixel
  std::vector<float> gx_, gy_;            // omni: floor point per pixel
  std::vector<std::uint8_t> valid_;
};

/// Colour table and per-camera geometry, loaded once per process.
struct VisionAssets {
  vision::ColourTable table;
  std::vector<std::unique_ptr<CameraGround>> ground;  // per camera index, never null
  std::vector<std::string> warnings;                  // said at start-up by reflex-vision
  /// [init-only] Colours from cfg.colours (built-in defaults when it is empty), geometry from
  /// each camera's calibration (scaled to the camera's size). A missing or unreadable
  /// calibration is an error naming the file and the key: there is no run without geometry.
  static Result<std::unique_ptr<VisionAssets>> load(const RobotConfig& cfg);
};

}  // namespace reflex::pipeline
