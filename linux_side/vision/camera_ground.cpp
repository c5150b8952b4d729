// CameraGround: bilinear floor lookups and the height correction along the ray.
#include "linux_side/vision/camera_ground.hpp"

#include <cmath>

namespace reflex::vision {

Result<std::unique_ptr<CameraGround>> CameraGround::create(const geometry::CameraModel& model) {
  auto lut = geometry::GroundLut::build(model);
  if (!lut) return Unexpected<Error>{lut.error()};
  return std::unique_ptr<CameraGround>(
      new CameraGround(std::move(*lut), model.camera_position(), model.kind() == geometry::CameraKind::perspective));
}

bool CameraGround::to_ground(float u, float v, float height_m, GroundPos& out) const noexcept {
  if (!(u >= 0 && v >= 0)) return false;  // also rejects NaN
  const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
  const double fx = u - static_cast<float>(x0), fy = v - static_cast<float>(y0);
  geometry::GroundPoint p00, p10, p01, p11;
  if (!lut_.lookup(x0, y0, p00)) return false;
  // Neighbours missing (image edge, horizon): fall back to the pixel's own value.
  if (!lut_.lookup(x0 + 1, y0, p10)) p10 = p00;
  if (!lut_.lookup(x0, y0 + 1, p01)) p01 = p00;
  if (!lut_.lookup(x0 + 1, y0 + 1, p11)) p11 = p10;
  double gx = (p00.x * (1 - fx) + p10.x * fx) * (1 - fy) + (p01.x * (1 - fx) + p11.x * fx) * fy;
  double gy = (p00.y * (1 - fx) + p10.y * fx) * (1 - fy) + (p01.y * (1 - fx) + p11.y * fx) * fy;
  if (perspective_ && height_m != 0.f) {
    // The ray from the optical centre C through the floor point P meets height h at
    // C + (P - C) * (C.z - h) / C.z.
    if (!(centre_.z > static_cast<double>(height_m))) return false;
    const double t = (centre_.z - height_m) / centre_.z;
    gx = centre_.x + (gx - centre_.x) * t;
    gy = centre_.y + (gy - centre_.y) * t;
  }
  out = GroundPos{static_cast<float>(gx), static_cast<float>(gy)};
  return true;
}

}  // namespace reflex::vision
