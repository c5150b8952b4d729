// GroundModel: node tables from the camera model, bilinear lookups, sphere sizes.
#include "linux_side/geometry/ground_model.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::geometry {
namespace {

constexpr float kHorizonZ = -1e-6f;  // rays must point down at least this much to meet a plane below

}  // namespace

Result<GroundModel> GroundModel::create(const CameraModel& model) {
  GroundModel g(model);
  g.w_ = model.width();
  g.h_ = model.height();
  const auto pixels = static_cast<std::size_t>(g.w_) * static_cast<std::size_t>(g.h_);
  g.s_ = 1;
  while (pixels / (static_cast<std::size_t>(g.s_) * static_cast<std::size_t>(g.s_)) > kMaxNodes) ++g.s_;
  // Stride 1: a node per pixel (index v * w + u). Otherwise one extra node past the last pixel so
  // every image point has four nodes around it.
  g.nx_ = g.s_ == 1 ? g.w_ : (g.w_ - 1) / g.s_ + 2;
  g.ny_ = g.s_ == 1 ? g.h_ : (g.h_ - 1) / g.s_ + 2;
  const auto n = static_cast<std::size_t>(g.nx_) * static_cast<std::size_t>(g.ny_);
  std::vector<ImagePoint> px(n);
  for (int j = 0; j < g.ny_; ++j)
    for (int i = 0; i < g.nx_; ++i)
      px[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx_) + static_cast<std::size_t>(i)] = {double(i * g.s_),
                                                                                                       double(j * g.s_)};
  g.floor_.assign(n, GroundPos{});
  g.valid_.assign(n, 0);
  if (model.kind() == CameraKind::perspective) {
    std::vector<Vec3> rays(n);
    if (!model.image_to_rays(px, rays))
      return fail(Errc::invalid_argument, "camera '" + model.spec().name + "': no rays for a perspective model");
    const Vec3 c = model.camera_position();
    g.rays_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3& r = rays[i];
      g.rays_[i] = RayF{static_cast<float>(r.x), static_cast<float>(r.y), static_cast<float>(r.z)};
      if (g.rays_[i].z < kHorizonZ) {
        const double t = c.z / -r.z;
        g.floor_[i] = GroundPos{static_cast<float>(c.x + t * r.x), static_cast<float>(c.y + t * r.y)};
        g.valid_[i] = 1;
      }
    }
  } else {
    std::vector<std::optional<GroundPoint>> gp(n);
    model.image_to_ground(px, gp);
    for (std::size_t i = 0; i < n; ++i) {
      if (!gp[i]) continue;
      g.floor_[i] = GroundPos{static_cast<float>(gp[i]->x), static_cast<float>(gp[i]->y)};
      g.valid_[i] = 1;
    }
  }
  return g;
}

bool GroundModel::cell(float u, float v, std::size_t& i00, float& fx, float& fy) const noexcept {
  if (!(u >= -0.5f && v >= -0.5f && u < static_cast<float>(w_) - 0.5f && v < static_cast<float>(h_) - 0.5f)) return false;
  const float inv = 1.0f / static_cast<float>(s_);
  const float nu = std::clamp(u, 0.f, static_cast<float>(w_ - 1)) * inv;
  const float nv = std::clamp(v, 0.f, static_cast<float>(h_ - 1)) * inv;
  const int i = std::min(static_cast<int>(nu), nx_ - 1), j = std::min(static_cast<int>(nv), ny_ - 1);
  fx = nu - static_cast<float>(i);
  fy = nv - static_cast<float>(j);
  i00 = static_cast<std::size_t>(j) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(i);
  return true;
}

bool GroundModel::ray(float u, float v, RayF& out) const noexcept {
  if (rays_.empty()) return false;
  std::size_t i00;
  float fx, fy;
  if (!cell(u, v, i00, fx, fy)) return false;
  const std::size_t dx = fx > 0 ? 1 : 0, dy = fy > 0 ? static_cast<std::size_t>(nx_) : 0;
  const RayF &a = rays_[i00], &b = rays_[i00 + dx], &c = rays_[i00 + dy], &d = rays_[i00 + dx + dy];
  const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
  out = RayF{w00 * a.x + w10 * b.x + w01 * c.x + w11 * d.x, w00 * a.y + w10 * b.y + w01 * c.y + w11 * d.y,
             w00 * a.z + w10 * b.z + w01 * c.z + w11 * d.z};
  return true;
}

bool GroundModel::to_ground(float u, float v, float height_m, GroundPos& out) const noexcept {
  if (!rays_.empty()) {
    RayF r;
    if (!ray(u, v, r) || !(r.z < kHorizonZ)) return false;
    const Vec3 c = model_.camera_position();
    const double t = (static_cast<double>(height_m) - c.z) / r.z;  // r need not be unit length
    if (!(t > 0)) return false;
    out = GroundPos{static_cast<float>(c.x + t * r.x), static_cast<float>(c.y + t * r.y)};
    return true;
  }
  std::size_t i00;
  float fx, fy;
  if (!cell(u, v, i00, fx, fy)) return false;
  const std::size_t dx = fx > 0 ? 1 : 0, dy = fy > 0 ? static_cast<std::size_t>(nx_) : 0;
  const std::size_t idx[4] = {i00, i00 + dx, i00 + dy, i00 + dx + dy};
  if (!(valid_[idx[0]] && valid_[idx[1]] && valid_[idx[2]] && valid_[idx[3]])) {
    // On the map's rim: the nearest node decides.
    const std::size_t near = idx[(fx >= 0.5f ? 1 : 0) + (fy >= 0.5f ? 2 : 0)];
    if (!valid_[near]) return false;
    out = floor_[near];
    return true;
  }
  const float w00 = (1 - fx) * (1 - fy), w10 = fx * (1 - fy), w01 = (1 - fx) * fy, w11 = fx * fy;
  const GroundPos &a = floor_[idx[0]], &b = floor_[idx[1]], &c = floor_[idx[2]], &d = floor_[idx[3]];
  out = GroundPos{w00 * a.x + w10 * b.x + w01 * c.x + w11 * d.x, w00 * a.y + w10 * b.y + w01 * c.y + w11 * d.y};
  return true;
}

float GroundModel::sphere_radius_px(float u, float v, float radius_m) const noexcept {
  // From the model's own tables, the same rays the renderers and trackers use (not the forward
  // lens polynomial, which is extrapolated beyond the image): the local pixel scale at (u, v)
  // times the sphere's angular (perspective) or floor (omni) radius.
  if (!(radius_m > 0)) return 0.f;
  const float ua = std::clamp(u - 0.5f, 0.f, static_cast<float>(w_ - 2)), va = std::clamp(v - 0.5f, 0.f, static_cast<float>(h_ - 2));
  if (kind() == CameraKind::perspective) {
    GroundPos g;
    RayF r0, rx, ry;
    if (!to_ground(u, v, radius_m, g) || !ray(ua, va, r0) || !ray(ua + 1, va, rx) || !ray(ua, va + 1, ry)) return 0.f;
    const Vec3 o = model_.camera_position();
    const double l = std::sqrt((g.x - o.x) * (g.x - o.x) + (g.y - o.y) * (g.y - o.y) + (radius_m - o.z) * (radius_m - o.z));
    if (!(l > 1.05 * radius_m)) return 0.f;
    auto angle = [](const RayF& a, const RayF& b) {
      const double d = (double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z) /
                       std::sqrt((double(a.x) * a.x + double(a.y) * a.y + double(a.z) * a.z) * (double(b.x) * b.x + double(b.y) * b.y + double(b.z) * b.z));
      return std::acos(std::clamp(d, -1.0, 1.0));
    };
    const double ah = angle(r0, rx), av = angle(r0, ry);  // radians per pixel
    if (!(ah > 0) || !(av > 0)) return 0.f;
    const double alpha = std::asin(radius_m / l);
    return static_cast<float>(alpha * 0.5 * (1 / ah + 1 / av));
  }
  GroundPos c, gx, gy;
  if (!to_ground(u, v, 0.f, c) || !to_ground(ua, va, 0.f, c) || !to_ground(ua + 1, va, 0.f, gx) || !to_ground(ua, va + 1, 0.f, gy)) return 0.f;
  const double mx = std::hypot(gx.x - c.x, gx.y - c.y), my = std::hypot(gy.x - c.x, gy.y - c.y);  // metres per pixel
  if (!(mx > 0) || !(my > 0)) return 0.f;
  return static_cast<float>(radius_m * 0.5 * (1 / mx + 1 / my));
}

}  // namespace reflex::geometry
