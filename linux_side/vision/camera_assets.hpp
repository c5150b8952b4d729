// Everything one camera's trackers need, loaded from its camera file: the colour table (its
// calibration, compiled for the range the camera delivers), the one image-to-ground model, and the
// vision keys (obstacle scan, self mask). The robot (pipeline::VisionAssets), the evaluator and
// reflex-calibrate all load cameras through this. Problems are values: an error stops, warnings
// say what was defaulted (the caller prints them). [init-only]
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/geometry/ground_model.hpp"
#include "linux_side/vision/camera_vision.hpp"
#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct CameraAssets {
  std::string name;
  ColourConfig colours;                            // the calibration in use
  std::unique_ptr<ColourTable> table;              // compiled for vision.range
  std::unique_ptr<geometry::GroundModel> ground;   // nullptr: no geometry (ground positions off)...
  std::string geometry_error;                      // ...and why (the calibration's load error)
  CameraVision vision;
  std::vector<std::string> warnings;
};

/// [init-only] Camera `name` at width x height from `camera_file` (OpenCV calibration + vision
/// keys; the geometry is scaled to the size). Colours: the camera file's `colours` if it names one,
/// else `robot_colours`, else the built-in defaults (with a warning).
Result<CameraAssets> load_camera_assets(const std::string& name, const std::string& camera_file, int width, int height,
                                        const std::string& robot_colours);

}  // namespace reflex::vision
