// Vision assets of a robot config: the colour table and each camera's image-to-ground model,
// loaded once (see assets.hpp).
#include "linux_side/pipeline/assets.hpp"

#include <cmath>

#include "linux_side/vision/colour_config.hpp"

namespace reflex::pipeline {

// ---- geometry ------------------------------------------------------------------------------------

Result<std::unique_ptr<CameraGround>> CameraGround::create(const geometry::CameraModel& model) {
  std::unique_ptr<CameraGround> g(new CameraGround());
  g->w_ = model.width();
  g->h_ = model.height();
  const auto n = static_cast<std::size_t>(g->w_) * static_cast<std::size_t>(g->h_);
  std::vector<geometry::ImagePoint> px(n);
  for (int v = 0; v < g->h_; ++v)
    for (int u = 0; u < g->w_; ++u) px[static_cast<std::size_t>(v * g->w_ + u)] = {double(u), double(v)};
  if (model.kind() == geometry::CameraKind::perspective) {
    std::vector<geometry::Vec3> rays(n);
    if (!model.image_to_rays(px, rays)) return fail(Errc::invalid_argument, "camera '" + model.spec().name + "': no rays");
    g->perspective_ = true;
    g->centre_ = model.camera_position();
    g->rx_.resize(n);
    g->ry_.resize(n);
    g->rz_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      g->rx_[i] = static_cast<float>(rays[i].x);
      g->ry_[i] = static_cast<float>(rays[i].y);
      g->rz_[i] = static_cast<float>(rays[i].z);
    }
  } else {
    std::vector<std::optional<geometry::GroundPoint>> gp(n);
    model.image_to_ground(px, gp);
    g->gx_.resize(n);
    g->gy_.resize(n);
    g->valid_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      g->valid_[i] = gp[i].has_value();
      if (gp[i]) {
        g->gx_[i] = static_cast<float>(gp[i]->x);
        g->gy_[i] = static_cast<float>(gp[i]->y);
      }
    }
  }
  return g;
}

bool CameraGround::to_ground(float u, float v, float height_m, vision::GroundPos& out) const noexcept {
  const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
  if (iu < 0 || iv < 0 || iu >= w_ || iv >= h_) return false;
  const auto i = static_cast<std::size_t>(iv) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(iu);
  if (perspective_) {
    const double dz = rz_[i];
    if (dz >= -1e-6) return false;  // at or above the horizon
    const double t = (height_m - centre_.z) / dz;
    if (t <= 0) return false;
    out.x = static_cast<float>(centre_.x + t * rx_[i]);
    out.y = static_cast<float>(centre_.y + t * ry_[i]);
    return true;
  }
  if (!valid_[i]) return false;
  out.x = gx_[i];
  out.y = gy_[i];
  return true;
}

Result<std::unique_ptr<VisionAssets>> VisionAssets::load(const RobotConfig& cfg) {
  auto a = std::make_unique<VisionAssets>();
  vision::ColourConfig colours = vision::default_colour_config();
  if (!cfg.colours.empty()) {
    auto c = vision::load_colour_config(cfg.colours);
    if (!c) return fail(c.error().code, cfg.where_colours.str() + ": colours: " + c.error().message);
    colours = std::move(*c);
  }
  a->table = vision::compile(colours);
  for (const auto& cam : cfg.cameras) {
    const auto path = cam.calibration.empty() ? "config/cameras/" + cam.name + ".yaml" : cam.calibration;
    auto m = geometry::CameraModel::load(path);
    if (!m) {
      // No silent fallback: without its geometry the camera's trackers would publish image
      // pixels where every reader expects metres (an obstacle "153 m" away).
      const auto& at = cam.calibration.empty() ? cam.where : cam.where_calibration;
      return fail(m.error().code, at.str() + ": cameras." + cam.name + ".calibration: " + m.error().message +
                                      " — camera '" + cam.name + "' has no geometry, so its hard task cannot start; fix the "
                                      "path or calibrate the camera");
    }
    if (m->width() != cam.width || m->height() != cam.height) {
      auto s = m->scaled_to(cam.width, cam.height);
      if (!s) return fail(s.error().code, path + ": " + s.error().message + " (camera '" + cam.name + "' is " +
                                              std::to_string(cam.width) + "x" + std::to_string(cam.height) + ")");
      m = std::move(s);
    }
    auto g = CameraGround::create(*m);
    if (!g) return Unexpected<Error>{g.error()};
    a->ground.push_back(std::move(*g));
  }
  return a;
}

}  // namespace reflex::pipeline
