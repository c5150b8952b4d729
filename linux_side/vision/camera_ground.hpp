// ImageToGround for a geometry::CameraModel: a per-pixel floor table (geometry::GroundLut, built
// once) read with bilinear interpolation, plus the exact ray correction for points above the floor
// (front camera). Lookups are table reads only — no OpenCV call, no allocation: [rt-safe].
#pragma once

#include <memory>

#include "linux_side/geometry/camera_model.hpp"
#include "linux_side/vision/result.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

class CameraGround final : public ImageToGround {
 public:
  /// [init-only] Builds the floor table of `model` (at the model's resolution).
  static Result<std::unique_ptr<CameraGround>> create(const geometry::CameraModel& model);
  /// [rt-safe] Floor (height 0) or the plane at height_m (perspective: along the pixel's ray;
  /// omni: the radial map already gives floor positions of what is seen, height is ignored).
  bool to_ground(float u, float v, float height_m, GroundPos& out) const noexcept override;
  int width() const noexcept { return lut_.width(); }
  int height() const noexcept { return lut_.height(); }

 private:
  CameraGround(geometry::GroundLut lut, geometry::Vec3 centre, bool perspective)
      : lut_(std::move(lut)), centre_(centre), perspective_(perspective) {}
  geometry::GroundLut lut_;
  geometry::Vec3 centre_;
  bool perspective_;
};

}  // namespace reflex::vision
