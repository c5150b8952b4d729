// Camera geometry: image point <-> ground point relative to the robot (x forward, y left, metres),
// for the front perspective camera (OpenCV pinhole + distortion, mounted at a pose) and the omni
// camera (radial distance map). Models are immutable after creation, so threads may share them.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "shared/error.hpp"

namespace reflex::geometry {

/// A pixel position (u right, v down; pixel centres at integers, as OpenCV).
struct ImagePoint {
  double u = 0, v = 0;
};

/// A point on the floor relative to the robot: x forward, y left, metres.
struct GroundPoint {
  double x = 0, y = 0;
};

/// A point or direction relative to the robot: x forward, y left, z up, metres.
struct Vec3 {
  double x = 0, y = 0, z = 0;
};

enum class CameraKind : std::uint8_t { perspective, omni };

/// Pinhole intrinsics and OpenCV distortion (k1 k2 p1 p2 [k3 [k4 k5 k6]]: 4, 5 or 8 values).
struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;  // empty = none
};

/// Where a perspective camera sits on the robot. The optical axis points along yaw (0 = forward),
/// tilted down by tilt_deg; image rows are horizontal (no roll).
struct CameraPose {
  double height_m = 0.8;   // optical centre above the floor
  double tilt_deg = 25.0;  // down from horizontal
  double yaw_deg = 0.0;    // left of forward
  double forward_m = 0.0;  // optical centre ahead of the robot centre
  double left_m = 0.0;
};

/// Omni radial distance map: ground distance (metres) at increasing image radii (pixels) from
/// the centre, interpolated linearly; both sequences strictly increasing, the first pair (0, 0).
/// forward_angle_deg: image direction of the robot's forward axis, counter-clockwise from image
/// up (0 = forward is image up, robot left is image left, as seen from above).
struct RadialMap {
  std::vector<double> radius_px;
  std::vector<double> distance_m;
  double forward_angle_deg = 0.0;
};

/// A camera's full description, as read from its calibration file.
struct CameraSpec {
  CameraKind kind = CameraKind::perspective;
  std::string name;  // "front", "omni" (from the file name or the file's camera_name key)
  int width = 0, height = 0;
  Intrinsics intrinsics;
  CameraPose pose;    // perspective: the mount; omni: height_m only (informational)
  RadialMap radial;   // omni only
};

class CameraModel {
 public:
  /// [init-only] Validate a spec and build the model. Errors name the offending field.
  static Result<CameraModel> create(const CameraSpec& spec);
  /// [init-only] Read an OpenCV calibration file (cv::FileStorage YAML/XML as OpenCV's calibration
  /// tools write it: image_width, image_height, camera_matrix, distortion_coefficients) plus our
  /// keys camera_type (perspective|omni), pose {height_m, tilt_deg, yaw_deg, forward_m, left_m}
  /// and, for omni, radial_map {radius_px, distance_m, forward_angle_deg}. Errors: "file: key: ...".
  static Result<CameraModel> load(const std::string& path);
  /// [init-only] The same camera at another resolution of the same aspect ratio (intrinsics and
  /// radial map scaled); an error for a different aspect ratio.
  Result<CameraModel> scaled_to(int width, int height) const;
  /// [non-rt] Write the spec as an OpenCV calibration file (what load() reads).
  Result<void> save(const std::string& path) const;

  const CameraSpec& spec() const noexcept { return spec_; }
  CameraKind kind() const noexcept { return spec_.kind; }
  int width() const noexcept { return spec_.width; }
  int height() const noexcept { return spec_.height; }

  /// [non-rt] Image -> floor. Front: undistort (cv::undistortPoints), cast the ray, intersect the
  /// floor; nullopt at or above the horizon. Omni: radial map; nullopt beyond the map.
  std::optional<GroundPoint> image_to_ground(ImagePoint p) const;
  /// [non-rt] Batch image -> floor (one OpenCV call for all points); invalid points get nullopt.
  void image_to_ground(std::span<const ImagePoint> in, std::span<std::optional<GroundPoint>> out) const;
  /// [rt-safe] Floor -> image (with the lens distortion). nullopt if the point is behind the camera,
  /// outside the lens model's valid range, or beyond the omni map. The result may lie outside
  /// the image: check with in_image().
  std::optional<ImagePoint> ground_to_image(GroundPoint g) const noexcept;
  /// [rt-safe] A 3-D point relative to the robot -> image. Perspective only (omni: the point's
  /// floor position, i.e. an ideal top-down view).
  std::optional<ImagePoint> point_to_image(Vec3 p) const noexcept;
  /// [non-rt] Perspective: unit ray directions (robot frame) of image points, from the optical
  /// centre (camera_position()). Omni: not meaningful, returns false.
  bool image_to_rays(std::span<const ImagePoint> in, std::span<Vec3> out) const;
  /// [rt-safe] The optical centre relative to the robot (perspective; omni: (0, 0, height)).
  Vec3 camera_position() const noexcept { return centre_; }
  /// [non-rt] Undistorted normalized coordinates (x/z, y/z in the camera frame) of image points
  /// (cv::undistortPoints, iterated to convergence). Omni: pixel coordinates relative to the
  /// centre after undistortion.
  void undistort(std::span<const ImagePoint> in, std::span<ImagePoint> out) const;
  /// [rt-safe] OpenCV's distortion model applied to normalized coordinates.
  ImagePoint distort_normalized(double x, double y) const noexcept;
  /// [rt-safe] Is the point inside the image (pixel centres 0..w-1, with a margin of half a pixel)?
  bool in_image(ImagePoint p) const noexcept {
    return p.u >= -0.5 && p.v >= -0.5 && p.u < spec_.width - 0.5 && p.v < spec_.height - 0.5;
  }
  /// Omni: ground distance of an image radius (pixels) and the inverse (linear interpolation).
  double omni_radius_to_distance(double r_px) const noexcept;
  double omni_distance_to_radius(double d_m) const noexcept;
  double omni_max_distance() const noexcept { return spec_.radial.distance_m.empty() ? 0 : spec_.radial.distance_m.back(); }

 private:
  CameraModel() = default;
  CameraSpec spec_;
  // Perspective: camera axes in the robot frame (columns of camera->robot rotation).
  Vec3 ax_{}, ay_{}, az_{};
  Vec3 centre_{};
  double r_valid_ = 0;  // normalized radius up to which the distortion is monotonic
  std::array<double, 8> k_{};  // k1 k2 p1 p2 k3 k4 k5 k6
};

}  // namespace reflex::geometry
