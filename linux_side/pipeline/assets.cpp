// Vision assets of a robot config: each camera's vision::CameraAssets, loaded once (see assets.hpp).
#include "linux_side/pipeline/assets.hpp"

namespace reflex::pipeline {

Result<std::unique_ptr<VisionAssets>> VisionAssets::load(const RobotConfig& cfg) {
  auto a = std::make_unique<VisionAssets>();
  // The robot's colour file, when it names one, must load even if every camera names its own:
  // a broken file given in robot.yaml is a config error, not something to run past.
  if (!cfg.colours.empty())
    if (auto c = vision::load_colour_config(cfg.colours); !c)
      return fail(c.error().code, cfg.where_colours.str() + ": colours: " + c.error().message);
  for (const auto& cam : cfg.cameras) {
    const auto path = cam.calibration.empty() ? "config/cameras/" + cam.name + ".yaml" : cam.calibration;
    const auto& at = cam.calibration.empty() ? cam.where : cam.where_calibration;
    auto c = vision::load_camera_assets(cam.name, path, cam.width, cam.height, cfg.colours);
    if (!c) return fail(c.error().code, at.str() + ": cameras." + cam.name + ".calibration: " + c.error().message);
    if (!c->ground) {
      // No silent fallback: without its geometry the camera's trackers would publish image
      // pixels where every reader expects metres (an obstacle "153 m" away).
      return fail(Errc::invalid_argument, at.str() + ": cameras." + cam.name + ".calibration: " + c->geometry_error +
                                              " — camera '" + cam.name + "' has no geometry, so its hard task cannot start; fix the "
                                              "path or calibrate the camera");
    }
    for (auto& w : c->warnings) a->warnings.push_back(std::move(w));
    a->cameras.push_back(std::move(*c));
  }
  return a;
}

}  // namespace reflex::pipeline
