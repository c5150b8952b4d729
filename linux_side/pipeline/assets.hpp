// The vision assets of a robot config, loaded once per run (the supervisor loads them and its
// forked children inherit them): per camera, its colour table (compiled for the range it
// delivers), the one image-to-ground model (geometry::GroundModel), its obstacle-scan geometry
// and self mask — vision::CameraAssets, from the camera's file. [init-only] to load; lookups are
// [rt-safe].
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/vision/camera_assets.hpp"
#include "shared/error.hpp"

namespace reflex::pipeline {

struct VisionAssets {
  std::vector<vision::CameraAssets> cameras;  // per camera index, each with its geometry
  std::vector<std::string> warnings;          // said at start-up by reflex-vision
  /// [init-only] Each camera from its calibration file (config/cameras/<name>.yaml unless
  /// cameras.<name>.calibration says otherwise), at the camera's size; colours from the camera
  /// file's `colours`, else cfg.colours, else the built-in defaults. A missing or unreadable
  /// calibration (or colour file) is an error naming the file and the key: there is no run
  /// without geometry.
  static Result<std::unique_ptr<VisionAssets>> load(const RobotConfig& cfg);
};

}  // namespace reflex::pipeline
