// Camera models: validation, OpenCV calibration-file I/O, and the image <-> floor mappings.
#include "linux_side/geometry/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace reflex::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double deg2rad(double d) { return d * kPi / 180.0; }

Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// undistortPoints' default is 5 iterations, too few at the edge of a ~106 deg lens; iterate until
// the step is negligible.
const cv::TermCriteria kUndistortCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);

cv::Mat camera_matrix(const Intrinsics& in) {
  return (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
}
cv::Mat dist_coeffs(const Intrinsics& in) {
  if (in.distortion.empty()) return cv::Mat();
  return cv::Mat(in.distortion, true).reshape(1, 1);
}

std::string where(const std::string& file, const std::string& key) { return file + ": " + key + ": "; }

}  // namespace

Result<CameraModel> CameraModel::create(const CameraSpec& spec) {
  const std::string n = spec.name.empty() ? std::string("camera") : spec.name;
  if (spec.width <= 0 || spec.height <= 0 || spec.width > 4096 || spec.height > 4096)
    return fail(Errc::invalid_argument, n + ": image size " + std::to_string(spec.width) + "x" +
                                            std::to_string(spec.height) + " is not in 1..4096");
  const auto& in = spec.intrinsics;
  if (!(in.fx > 0) || !(in.fy > 0)) return fail(Errc::invalid_argument, n + ": camera_matrix: fx and fy must be > 0");
  const auto nd = in.distortion.size();
  if (nd != 0 && nd != 4 && nd != 5 && nd != 8)
    return fail(Errc::unsupported, n + ": distortion_coefficients: " + std::to_string(nd) +
                                       " values; expected 4, 5 or 8 (k1 k2 p1 p2 [k3 [k4 k5 k6]])");
  for (double d : in.distortion)
    if (!std::isfinite(d)) return fail(Errc::invalid_argument, n + ": distortion_coefficients: not finite");

  CameraModel m;
  m.spec_ = spec;
  // OpenCV order: k1 k2 p1 p2 k3 k4 k5 k6.
  for (std::size_t i = 0; i < nd; ++i) m.k_[i] = in.distortion[i];

  // Valid range of the radial model: up to where r_d(r) stops increasing (beyond it the
  // polynomial folds back and projections would be ghosts).
  m.r_valid_ = 10.0;
  double prev = 0;
  for (double r = 0.001; r < 10.0; r += 0.001) {
    const ImagePoint d = m.distort_normalized(r, 0);
    const ImagePoint d2 = m.distort_normalized(0, r);
    const double rd = std::min(d.u, d2.v);
    if (rd <= prev) {
      m.r_valid_ = (r - 0.001) * 0.98;
      break;
    }
    prev = rd;
  }

  if (spec.kind == CameraKind::perspective) {
    const auto& p = spec.pose;
    if (!(p.height_m > 0) || p.height_m > 10) return fail(Errc::invalid_argument, n + ": pose.height_m must be in (0, 10]");
    if (!(p.tilt_deg > -89) || !(p.tilt_deg < 89)) return fail(Errc::invalid_argument, n + ": pose.tilt_deg must be in (-89, 89)");
    const double t = deg2rad(p.tilt_deg), y = deg2rad(p.yaw_deg);
    m.az_ = {std::cos(t) * std::cos(y), std::cos(t) * std::sin(y), -std::sin(t)};
    m.ax_ = {std::sin(y), -std::cos(y), 0};
    m.ay_ = cross(m.az_, m.ax_);
    m.centre_ = {p.forward_m, p.left_m, p.height_m};
  } else {
    const auto& r = spec.radial;
    if (r.radius_px.size() != r.distance_m.size() || r.radius_px.size() < 2)
      return fail(Errc::invalid_argument, n + ": radial_map: radius_px and distance_m need the same length (>= 2)");
    if (r.radius_px[0] != 0 || r.distance_m[0] != 0)
      return fail(Errc::invalid_argument, n + ": radial_map: the first pair must be (0, 0)");
    for (std::size_t i = 1; i < r.radius_px.size(); ++i)
      if (!(r.radius_px[i] > r.radius_px[i - 1]) || !(r.distance_m[i] > r.distance_m[i - 1]))
        return fail(Errc::invalid_argument, n + ": radial_map: entry " + std::to_string(i) +
                                                " is not strictly increasing in radius_px and distance_m");
    m.centre_ = {0, 0, spec.pose.height_m};
  }
  return m;
}

Result<CameraModel> CameraModel::scaled_to(int width, int height) const {
  if (width == spec_.width && height == spec_.height) return *this;
  if (width <= 0 || height <= 0) return fail(Errc::invalid_argument, spec_.name + ": cannot scale to a non-positive size");
  const double s = static_cast<double>(width) / spec_.width;
  const double sv = static_cast<double>(height) / spec_.height;
  if (std::abs(s - sv) > 1e-9)
    return fail(Errc::invalid_argument, spec_.name + ": " + std::to_string(width) + "x" + std::to_string(height) +
                                            " has another aspect ratio than the calibration (" +
                                            std::to_string(spec_.width) + "x" + std::to_string(spec_.height) + ")");
  CameraSpec sp = spec_;
  sp.width = width;
  sp.height = height;
  sp.intrinsics.fx *= s;
  sp.intrinsics.fy *= s;
  sp.intrinsics.cx = (sp.intrinsics.cx + 0.5) * s - 0.5;
  sp.intrinsics.cy = (sp.intrinsics.cy + 0.5) * s - 0.5;
  for (auto& r : sp.radial.radius_px) r *= s;
  return create(sp);
}

ImagePoint CameraModel::distort_normalized(double x, double y) const noexcept {
  const auto& k = k_;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + k[0] * r2 + k[1] * r4 + k[4] * r6) / (1 + k[5] * r2 + k[6] * r4 + k[7] * r6);
  return ImagePoint{x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x),
                    y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y};
}

double CameraModel::omni_radius_to_distance(double r) const noexcept {
  const auto& rp = spec_.radial.radius_px;
  const auto& dm = spec_.radial.distance_m;
  if (rp.size() < 2) return 0;
  std::size_t i = 1;
  while (i + 1 < rp.size() && r > rp[i]) ++i;
  const double f = (r - rp[i - 1]) / (rp[i] - rp[i - 1]);
  return dm[i - 1] + f * (dm[i] - dm[i - 1]);
}

double CameraModel::omni_distance_to_radius(double d) const noexcept {
  const auto& rp = spec_.radial.radius_px;
  const auto& dm = spec_.radial.distance_m;
  if (rp.size() < 2) return 0;
  std::size_t i = 1;
  while (i + 1 < dm.size() && d > dm[i]) ++i;
  const double f = (d - dm[i - 1]) / (dm[i] - dm[i - 1]);
  return rp[i - 1] + f * (rp[i] - rp[i - 1]);
}

std::optional<ImagePoint> CameraModel::point_to_image(Vec3 p) const noexcept {
  const auto& in = spec_.intrinsics;
  if (spec_.kind == CameraKind::omni) return ground_to_image(GroundPoint{p.x, p.y});
  const Vec3 d{p.x - centre_.x, p.y - centre_.y, p.z - centre_.z};
  const double zc = dot(d, az_);
  if (zc <= 1e-6) return std::nullopt;
  const double x = dot(d, ax_) / zc, y = dot(d, ay_) / zc;
  if (x * x + y * y > r_valid_ * r_valid_) return std::nullopt;
  const ImagePoint n = distort_normalized(x, y);
  return ImagePoint{in.fx * n.u + in.cx, in.fy * n.v + in.cy};
}

std::optional<ImagePoint> CameraModel::ground_to_image(GroundPoint g) const noexcept {
  if (spec_.kind == CameraKind::perspective) return point_to_image(Vec3{g.x, g.y, 0});
  const double d = std::hypot(g.x, g.y);
  if (d > omni_max_distance()) return std::nullopt;
  const double r = omni_distance_to_radius(d);
  const double a = std::atan2(g.y, g.x) + deg2rad(spec_.radial.forward_angle_deg);
  // Ideal pixel offset from the centre, then the (usually zero) lens distortion.
  const auto& in = spec_.intrinsics;
  const double du = -r * std::sin(a), dv = -r * std::cos(a);
  const ImagePoint n = distort_normalized(du / in.fx, dv / in.fy);
  return ImagePoint{in.fx * n.u + in.cx, in.fy * n.v + in.cy};
}

void CameraModel::undistort(std::span<const ImagePoint> in, std::span<ImagePoint> out) const {
  const std::size_t n = std::min(in.size(), out.size());
  if (n == 0) return;
  std::vector<cv::Point2d> src(n), dst;
  for (std::size_t i = 0; i < n; ++i) src[i] = {in[i].u, in[i].v};
  const auto& ii = spec_.intrinsics;
  if (ii.distortion.empty()) {
    for (std::size_t i = 0; i < n; ++i) dst.push_back({(src[i].x - ii.cx) / ii.fx, (src[i].y - ii.cy) / ii.fy});
  } else {
    cv::undistortPoints(src, dst, camera_matrix(ii), dist_coeffs(ii), cv::noArray(), cv::noArray(), kUndistortCriteria);
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (spec_.kind == CameraKind::omni)
      out[i] = {dst[i].x * ii.fx, dst[i].y * ii.fy};
    else
      out[i] = {dst[i].x, dst[i].y};
  }
}

bool CameraModel::image_to_rays(std::span<const ImagePoint> in, std::span<Vec3> out) const {
  if (spec_.kind != CameraKind::perspective) return false;
  const std::size_t n = std::min(in.size(), out.size());
  std::vector<ImagePoint> norm(n);
  undistort(in.first(n), norm);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = norm[i].u, y = norm[i].v;
    Vec3 d{ax_.x * x + ay_.x * y + az_.x, ax_.y * x + ay_.y * y + az_.y, ax_.z * x + ay_.z * y + az_.z};
    const double l = std::sqrt(dot(d, d));
    out[i] = {d.x / l, d.y / l, d.z / l};
  }
  return true;
}

void CameraModel::image_to_ground(std::span<const ImagePoint> in, std::span<std::optional<GroundPoint>> out) const {
  const std::size_t n = std::min(in.size(), out.size());
  if (spec_.kind == CameraKind::perspective) {
    std::vector<Vec3> rays(n);
    image_to_rays(in.first(n), rays);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 d = rays[i];
      if (d.z > -1e-6) {
        out[i] = std::nullopt;
        continue;
      }
      const double t = centre_.z / -d.z;
      out[i] = GroundPoint{centre_.x + t * d.x, centre_.y + t * d.y};
    }
    return;
  }
  std::vector<ImagePoint> off(n);
  undistort(in.first(n), off);
  const double a0 = deg2rad(spec_.radial.forward_angle_deg);
  const double rmax = spec_.radial.radius_px.back();
  for (std::size_t i = 0; i < n; ++i) {
    const double du = off[i].u, dv = off[i].v;
    const double r = std::hypot(du, dv);
    if (r > rmax) {
      out[i] = std::nullopt;
      continue;
    }
    const double d = omni_radius_to_distance(r);
    const double a = std::atan2(-du, -dv) - a0;
    out[i] = GroundPoint{d * std::cos(a), d * std::sin(a)};
  }
}

std::optional<GroundPoint> CameraModel::image_to_ground(ImagePoint p) const {
  std::optional<GroundPoint> g;
  image_to_ground(std::span<const ImagePoint>(&p, 1), std::span<std::optional<GroundPoint>>(&g, 1));
  return g;
}

// ---- calibration files ----------------------------------------------------------------------

namespace {

// camera_type (perspective | omni) and camera_name.
Result<void> read_kind(const cv::FileStorage& fs, const std::string& path, CameraSpec& spec) {
  const cv::FileNode type = fs["camera_type"];
  std::string t = "perspective";
  if (!type.empty()) {
    if (!type.isString()) return fail(Errc::parse, where(path, "camera_type") + "not a string (perspective|omni)");
    t = static_cast<std::string>(type);
  }
  if (t == "perspective") {
    spec.kind = CameraKind::perspective;
  } else if (t == "omni") {
    spec.kind = CameraKind::omni;
  } else {
    return fail(Errc::parse, where(path, "camera_type") + "'" + t + "' is not perspective or omni");
  }
  const cv::FileNode cname = fs["camera_name"];
  spec.name = cname.isString() ? static_cast<std::string>(cname) : std::filesystem::path(path).stem().string();
  return {};
}

// camera_matrix and distortion_coefficients.
Result<void> read_intrinsics(const cv::FileStorage& fs, const std::string& path, CameraSpec& spec) {
  const cv::FileNode km = fs["camera_matrix"];
  if (km.empty()) return fail(Errc::parse, where(path, "camera_matrix") + "missing (a 3x3 !!opencv-matrix)");
  cv::Mat K;
  km >> K;
  if (K.rows != 3 || K.cols != 3) return fail(Errc::parse, where(path, "camera_matrix") + "not a 3x3 matrix");
  K.convertTo(K, CV_64F);
  spec.intrinsics.fx = K.at<double>(0, 0);
  spec.intrinsics.fy = K.at<double>(1, 1);
  spec.intrinsics.cx = K.at<double>(0, 2);
  spec.intrinsics.cy = K.at<double>(1, 2);

  const cv::FileNode dm = fs["distortion_coefficients"];
  if (dm.empty()) return fail(Errc::parse, where(path, "distortion_coefficients") + "missing (a 1xN or Nx1 !!opencv-matrix)");
  cv::Mat D;
  dm >> D;
  if (D.empty() || (D.rows != 1 && D.cols != 1))
    return fail(Errc::parse, where(path, "distortion_coefficients") + "not a 1xN or Nx1 matrix");
  D.convertTo(D, CV_64F);
  D = D.reshape(1, 1);
  spec.intrinsics.distortion.assign(D.ptr<double>(0), D.ptr<double>(0) + D.cols);
  bool all_zero = true;
  for (double d : spec.intrinsics.distortion) all_zero = all_zero && d == 0.0;
  if (all_zero) spec.intrinsics.distortion.clear();
  return {};
}

// pose (required for a perspective camera).
Result<void> read_pose(const cv::FileStorage& fs, const std::string& path, CameraSpec& spec) {
  const cv::FileNode pose = fs["pose"];
  if (spec.kind == CameraKind::perspective && pose.empty())
    return fail(Errc::parse, where(path, "pose") + "missing (a map with height_m, tilt_deg[, yaw_deg, forward_m, left_m])");
  if (!pose.empty()) {
    if (!pose.isMap()) return fail(Errc::parse, where(path, "pose") + "not a map");
    auto num = [&](const char* key, double& out, bool required) -> Result<void> {
      const cv::FileNode node = pose[key];
      if (node.empty()) {
        if (required) return fail(Errc::parse, where(path, std::string("pose.") + key) + "missing");
        return {};
      }
      if (!node.isReal() && !node.isInt()) return fail(Errc::parse, where(path, std::string("pose.") + key) + "not a number");
      out = static_cast<double>(node);
      return {};
    };
    const bool persp = spec.kind == CameraKind::perspective;
    if (auto r = num("height_m", spec.pose.height_m, true); !r) return Unexpected<Error>{r.error()};
    if (auto r = num("tilt_deg", spec.pose.tilt_deg, persp); !r) return Unexpected<Error>{r.error()};
    if (auto r = num("yaw_deg", spec.pose.yaw_deg, false); !r) return Unexpected<Error>{r.error()};
    if (auto r = num("forward_m", spec.pose.forward_m, false); !r) return Unexpected<Error>{r.error()};
    if (auto r = num("left_m", spec.pose.left_m, false); !r) return Unexpected<Error>{r.error()};
  }
  return {};
}

// An omni camera's radial_map.
Result<void> read_radial(const cv::FileStorage& fs, const std::string& path, CameraSpec& spec) {
  if (spec.kind == CameraKind::omni) {
    const cv::FileNode rm = fs["radial_map"];
    if (rm.empty() || !rm.isMap())
      return fail(Errc::parse, where(path, "radial_map") + "missing (a map with radius_px, distance_m, forward_angle_deg)");
    const cv::FileNode rp = rm["radius_px"], dd = rm["distance_m"], fa = rm["forward_angle_deg"];
    if (rp.empty() || !rp.isSeq()) return fail(Errc::parse, where(path, "radial_map.radius_px") + "missing or not a sequence");
    if (dd.empty() || !dd.isSeq()) return fail(Errc::parse, where(path, "radial_map.distance_m") + "missing or not a sequence");
    rp >> spec.radial.radius_px;
    dd >> spec.radial.distance_m;
    if (!fa.empty()) spec.radial.forward_angle_deg = static_cast<double>(fa);
  }
  return {};
}

}  // namespace

Result<CameraModel> CameraModel::load(const std::string& path) {
  if (!std::filesystem::exists(path))
    return fail(Errc::not_found, path + ": no such calibration file (an OpenCV FileStorage YAML, see config/cameras/)");
  CameraSpec spec;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) return fail(Errc::parse, path + ": cannot be read as an OpenCV FileStorage file (YAML/XML/JSON)");
    auto need_int = [&](const char* key, int& out) -> Result<void> {
      const cv::FileNode node = fs[key];
      if (node.empty()) return fail(Errc::parse, where(path, key) + "missing");
      if (!node.isInt() && !node.isReal()) return fail(Errc::parse, where(path, key) + "not a number");
      out = static_cast<int>(node);
      return {};
    };
    if (auto r = need_int("image_width", spec.width); !r) return Unexpected<Error>{r.error()};
    if (auto r = need_int("image_height", spec.height); !r) return Unexpected<Error>{r.error()};

    for (auto* read : {read_kind, read_intrinsics, read_pose, read_radial})
      if (auto r = read(fs, path, spec); !r) return Unexpected<Error>{r.error()};
  } catch (const cv::Exception& e) {
    return fail(Errc::parse, path + ": malformed OpenCV FileStorage file: " + e.msg);
  }
  auto m = create(spec);
  if (!m) return fail(m.error().code, path + ": " + m.error().message);
  return m;
}

Result<void> CameraModel::save(const std::string& path) const {
  try {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return fail(Errc::io, path + ": cannot open for writing");
    fs << "camera_name" << spec_.name;
    fs << "camera_type" << (spec_.kind == CameraKind::omni ? "omni" : "perspective");
    fs << "image_width" << spec_.width << "image_height" << spec_.height;
    fs << "camera_matrix" << camera_matrix(spec_.intrinsics);
    cv::Mat D = spec_.intrinsics.distortion.empty() ? cv::Mat::zeros(1, 5, CV_64F) : dist_coeffs(spec_.intrinsics);
    fs << "distortion_coefficients" << D;
    const auto& p = spec_.pose;
    fs << "pose" << "{" << "height_m" << p.height_m << "tilt_deg" << p.tilt_deg << "yaw_deg" << p.yaw_deg
       << "forward_m" << p.forward_m << "left_m" << p.left_m << "}";
    if (spec_.kind == CameraKind::omni) {
      fs << "radial_map" << "{" << "radius_px" << spec_.radial.radius_px << "distance_m" << spec_.radial.distance_m
         << "forward_angle_deg" << spec_.radial.forward_angle_deg << "}";
    }
  } catch (const cv::Exception& e) {
    return fail(Errc::io, path + ": " + e.msg);
  }
  return {};
}

}  // namespace reflex::geometry
