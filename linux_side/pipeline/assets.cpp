// Vision assets of a robot config: each camera's vision::CameraAssets, loaded once (see assets.hpp).
#include "linux_side/pipeline/assets.hpp"

namespace reflex::pipeline {

Result<std::unique_ptr<VisionAssets>> VisionAssets::load(const RobotConfig& cfg) {
  auto a = std::make_unique<VisionAssets>();
  for (const auto& cam : cfg.cameras) {
    const auto path = cam.calibration.empty() ? "config/cameras/" + cam.name + ".yaml" : cam.calibration;
    auto c = vision::load_camera_assets(cam.name, path, cam.width, cam.height, cfg.colours);
    if (!c) return Unexpected<Error>{c.error()};
    for (auto& w : c->warnings) a->warnings.push_back(std::move(w));
    a->cameras.push_back(std::move(*c));
  }
  return a;
}

}  // namespace reflex::pipeline
