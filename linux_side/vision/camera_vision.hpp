// What the vision code reads from a camera's file (config/cameras/<name>.yaml) besides its
// geometry: the colour range the camera delivers, its obstacle-scan geometry, its self mask (the
// pixels of our own robot: bumper, body, mirror supports; made by reflex-calibrate) and an
// optional per-camera colour calibration. The file is an OpenCV FileStorage file (what OpenCV's
// calibration tools write; linux_side/geometry reads its geometry keys), so it is read with
// cv::FileStorage here too. Problems come back as values: errors for what is wrong, warnings for
// what is missing and defaulted. [init-only] / [non-rt] throughout.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "linux_side/vision/ball_detector.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

/// The keys (all optional):
///   colour_range: studio                      # what the camera delivers (V4L2 YUYV: studio)
///   colours: front.colours.yaml               # this camera's colour calibration (relative to this file)
///   self_mask: omni.mask.png                  # 8-bit image, non-zero = our own robot (relative; scaled)
///   obstacle_scan:
///     centre: [0.5, 0.5]                      # fractions of width and height
///     radius: [0.08, 0.48]                    # fractions of the image height
///     angles_deg: [-180, 180]                 # 0 = image up, clockwise
///     rays: 64
///     sectors: 16
///     min_run: 0.025                          # fraction of the image height (along the ray)
///     min_width: 0.0125                       # fraction of the image height (across it)
///     max_distance_m: 0                       # with geometry, of an obstacle's foot; 0 = no limit
///     obstacle: not_free                      # not_free | classes
///     free_classes: [field, line, ball]
///     free_margin: [24, 12, 20]               # not_free: Y, M, P (degrees) beyond a free region still free
///     mask_margin: 0.005                      # fraction of the height around the self mask not scanned
///     obstacle_classes: [obstacle]
///   ball_search:                              # the ball detector's tunables (BallParams), any subset:
///     max_distance_m: 12                      #   metres on the floor (0 = no limit)
///     stand_gap_m: 0.4                        #   carpet within this far below a ball's foot
///     min_score: 0.22                         #   and min_radius_px, grid_step, tiny_radius_px,
///     tiny_min_score: 0.45                    #   max_candidates, max_pixels_fraction, denoise_sigma, ...
struct CameraVision {
  std::string file;
  ColourRange range = ColourRange::studio;
  std::string colours;       // resolved path, empty: the robot's colours
  bool has_scan = false;     // obstacle_scan present (else the tracker kind's built-in defaults)
  ScanParams scan;
  bool has_ball = false;     // ball_search present (else the built-in BallParams)
  BallParams ball;
  std::string self_mask_file;  // resolved path, empty: none
  std::vector<std::uint8_t> self_mask;  // width * height (after scaling), empty: none
  int width = 0, height = 0;
  std::vector<std::string> warnings;
};

/// [init-only] Read the vision keys of `camera_file` for frames of width x height (the self mask
/// is scaled to that size). A missing file is an error; missing keys are defaults (with a warning
/// for a missing obstacle_scan).
Result<CameraVision> load_camera_vision(const std::string& camera_file, int width, int height);

/// [non-rt] Load a self mask image (8-bit, non-zero = own robot) scaled (nearest) to width x height.
Result<std::vector<std::uint8_t>> load_self_mask(const std::string& png, int width, int height);
/// [non-rt] Write a self mask as PNG (255 = own robot).
Result<void> save_self_mask(const std::vector<std::uint8_t>& mask, int width, int height, const std::string& png);

}  // namespace reflex::vision
