// Camera geometry: calibration files (good and bad), image <-> floor round trips through the lens
// distortion, agreement with OpenCV's own projectPoints, omni radial map, scaling, and the one
// image-to-ground model built from them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/calib3d.hpp>

#include "linux_side/geometry/camera_model.hpp"
#include "linux_side/geometry/ground_model.hpp"

using namespace reflex::geometry;

namespace {

const std::string kFront = REFLEX_SOURCE_DIR "/config/cameras/front.yaml";
const std::string kOmni = REFLEX_SOURCE_DIR "/config/cameras/omni.yaml";

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("reflex_geom_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string read(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  EXPECT_NE(i, std::string::npos) << from;
  if (i != std::string::npos) s.replace(i, from.size(), to);
  return s;
}

TEST(Geometry, LoadsTheCalibrationFiles) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f) << f.error().message;
  EXPECT_EQ(f->kind(), CameraKind::perspective);
  EXPECT_EQ(f->width(), 320);
  EXPECT_EQ(f->height(), 240);
  EXPECT_EQ(f->spec().intrinsics.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(f->spec().pose.height_m, 0.8);
  auto o = CameraModel::load(kOmni);
  ASSERT_TRUE(o) << o.error().message;
  EXPECT_EQ(o->kind(), CameraKind::omni);
  EXPECT_GT(o->omni_max_distance(), 1.0);
}

TEST(Geometry, FrontFieldOfViewIsAbout106Degrees) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f);
  const double cy = f->spec().intrinsics.cy;
  std::vector<ImagePoint> px{{-0.5, cy}, {319.5, cy}};
  std::vector<ImagePoint> n(2);
  f->undistort(px, n);
  const double fov = (std::atan(-n[0].u) + std::atan(n[1].u)) * 180 / M_PI;
  EXPECT_NEAR(fov, 106, 2);
}

TEST(Geometry, MissingFileNamesThePath) {
  auto m = CameraModel::load("/nonexistent/front.yaml");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("/nonexistent/front.yaml"), std::string::npos);
}

TEST(Geometry, MissingKeyNamesFileAndKey) {
  const std::string text = read(kFront);
  const auto start = text.find("camera_matrix:");
  const auto end = text.find("distortion_coefficients:");
  ASSERT_NE(start, std::string::npos);
  const auto path = temp_file("nomatrix.yaml", text.substr(0, start) + text.substr(end));
  auto m = CameraModel::load(path);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find(path), std::string::npos) << m.error().message;
  EXPECT_NE(m.error().message.find("camera_matrix"), std::string::npos) << m.error().message;
  std::filesystem::remove(path);

  const auto p2 = temp_file("nopose.yaml", replace(text, "pose:", "pose_unused:"));
  auto m2 = CameraModel::load(p2);
  ASSERT_FALSE(m2);
  EXPECT_NE(m2.error().message.find("pose"), std::string::npos) << m2.error().message;
  std::filesystem::remove(p2);
}

TEST(Geometry, MalformedFilesFailCleanly) {
  const auto garbage = temp_file("garbage.yaml", "%YAML:1.0\n---\ncamera_matrix: [ 1, 2\n  : : ]]\n");
  auto m = CameraModel::load(garbage);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find(garbage), std::string::npos) << m.error().message;
  std::filesystem::remove(garbage);

  const std::string text = read(kFront);
  const auto bad_rows = temp_file("rows.yaml", replace(replace(text, "rows: 3", "rows: 1"), "cols: 3", "cols: 9"));
  auto m2 = CameraModel::load(bad_rows);
  ASSERT_FALSE(m2);
  EXPECT_NE(m2.error().message.find("camera_matrix"), std::string::npos) << m2.error().message;
  std::filesystem::remove(bad_rows);

  const auto bad_type = temp_file("type.yaml", replace(text, "camera_type: perspective", "camera_type: fisheye"));
  auto m3 = CameraModel::load(bad_type);
  ASSERT_FALSE(m3);
  EXPECT_NE(m3.error().message.find("camera_type"), std::string::npos) << m3.error().message;
  std::filesystem::remove(bad_type);

  const std::string omni = read(kOmni);
  const auto bad_map = temp_file("map.yaml", replace(omni, "0.135, 0.28", "0.28, 0.135"));
  auto m4 = CameraModel::load(bad_map);
  ASSERT_FALSE(m4);
  EXPECT_NE(m4.error().message.find("radial_map"), std::string::npos) << m4.error().message;
  std::filesystem::remove(bad_map);
}

// The forward model agrees with OpenCV's projectPoints (an independent implementation).
TEST(Geometry, ProjectionAgreesWithOpenCv) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f);
  const auto& in = f->spec().intrinsics;
  const double t = f->spec().pose.tilt_deg * M_PI / 180;
  // Robot -> camera rotation (rows = camera axes in the robot frame) as a Rodrigues vector.
  cv::Matx33d R(0, -1, 0, -std::sin(t), 0, -std::cos(t), std::cos(t), 0, -std::sin(t));
  cv::Vec3d rvec;
  cv::Rodrigues(R, rvec);
  const cv::Vec3d C(0, 0, f->spec().pose.height_m);
  const cv::Vec3d tvec = -(R * C);
  cv::Mat K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(0.5, 6), uy(-4, 4);
  int compared = 0;
  for (int i = 0; i < 300; ++i) {
    const GroundPoint g{ux(rng), uy(rng)};
    auto p = f->ground_to_image(g);
    if (!p || !f->in_image(*p)) continue;
    std::vector<cv::Point3d> obj{{g.x, g.y, 0}};
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rvec, tvec, K, in.distortion, img);
    EXPECT_NEAR(img[0].x, p->u, 1e-6);
    EXPECT_NEAR(img[0].y, p->v, 1e-6);
    ++compared;
  }
  EXPECT_GT(compared, 50);
}

void round_trip(const CameraModel& m, double tolerance_px) {
  int checked = 0;
  double worst = 0;
  const int step = std::max(1, m.width() / 40);
  for (int v = 0; v < m.height(); v += step)
    for (int u = 0; u < m.width(); u += step) {
      const ImagePoint p{u + 0.25, v + 0.75};
      const auto g = m.image_to_ground(p);
      if (!g) continue;
      if (m.kind() == CameraKind::perspective && std::hypot(g->x, g->y) > 30) continue;  // grazing rays
      const auto q = m.ground_to_image(*g);
      ASSERT_TRUE(q) << u << "," << v;
      worst = std::max(worst, std::hypot(q->u - p.u, q->v - p.v));
      ++checked;
    }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, tolerance_px) << m.spec().name << " " << m.width() << "x" << m.height();
}

TEST(Geometry, ImageGroundImageRoundTripWithinAPixel) {
  for (const auto& path : {kFront, kOmni}) {
    auto m = CameraModel::load(path);
    ASSERT_TRUE(m);
    round_trip(*m, 0.01);
    for (auto [w, h] : {std::pair{640, 480}, std::pair{1280, 960}}) {
      auto s = m->scaled_to(w, h);
      ASSERT_TRUE(s) << s.error().message;
      round_trip(*s, 0.01);
    }
  }
}

TEST(Geometry, FrontGroundMappingIsPlausible) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f);
  // The image centre looks 25 deg down from 0.8 m: 0.8 / tan(25 deg) = 1.72 m ahead.
  const auto& in = f->spec().intrinsics;
  auto g = f->image_to_ground({in.cx, in.cy});
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->x, 0.8 / std::tan(25 * M_PI / 180), 1e-6);
  EXPECT_NEAR(g->y, 0, 1e-6);
  // Left of the image is left of the robot; the top row is above the horizon.
  auto l = f->image_to_ground({10, 200});
  ASSERT_TRUE(l);
  EXPECT_GT(l->y, 0);
  EXPECT_FALSE(f->image_to_ground({160, 0}));
  // Behind the camera does not project.
  EXPECT_FALSE(f->ground_to_image({-1, 0}));
}

TEST(Geometry, OmniMapsForwardUpAndLeftLeft) {
  auto o = CameraModel::load(kOmni);
  ASSERT_TRUE(o);
  auto fwd = o->ground_to_image({0.5, 0});
  auto left = o->ground_to_image({0, 0.5});
  ASSERT_TRUE(fwd && left);
  EXPECT_LT(fwd->v, 119.5);
  EXPECT_NEAR(fwd->u, 159.5, 1e-9);
  EXPECT_LT(left->u, 159.5);
  // About 1 m of range at the image's half height.
  auto edge = o->image_to_ground({159.5, 0});
  ASSERT_TRUE(edge);
  EXPECT_NEAR(edge->x, 1.0, 0.1);
  EXPECT_FALSE(o->ground_to_image({5, 0}));
}

TEST(Geometry, ScalingNeedsTheSameAspectRatio) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f);
  auto bad = f->scaled_to(320, 200);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("aspect"), std::string::npos);
  // A floor point maps to the same place in relative image coordinates at any scale.
  auto big = f->scaled_to(1280, 960);
  ASSERT_TRUE(big);
  auto a = f->ground_to_image({2, 0.5});
  auto b = big->ground_to_image({2, 0.5});
  ASSERT_TRUE(a && b);
  EXPECT_NEAR((b->u + 0.5) / 4 - 0.5, a->u, 1e-9);
  EXPECT_NEAR((b->v + 0.5) / 4 - 0.5, a->v, 1e-9);
}

TEST(Geometry, SaveLoadRoundTrip) {
  for (const auto& path : {kFront, kOmni}) {
    auto m = CameraModel::load(path);
    ASSERT_TRUE(m);
    const auto out = (std::filesystem::temp_directory_path() / ("reflex_geom_save_" + std::to_string(::getpid()) + ".yaml")).string();
    ASSERT_TRUE(m->save(out));
    auto n = CameraModel::load(out);
    ASSERT_TRUE(n) << n.error().message;
    EXPECT_EQ(n->kind(), m->kind());
    auto a = m->ground_to_image({0.9, 0.3});
    auto b = n->ground_to_image({0.9, 0.3});
    ASSERT_TRUE(a && b);
    EXPECT_NEAR(a->u, b->u, 1e-9);
    EXPECT_NEAR(a->v, b->v, 1e-9);
    std::filesystem::remove(out);
  }
}

// The one image-to-ground model: its node tables agree with the camera model (the OpenCV path)
// at pixels and between them, at heights above the floor, on the omni map, and at sizes whose
// tables are subsampled.
TEST(GroundModel, MatchesTheCameraModel) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f);
  auto g = GroundModel::create(*f);
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_EQ(g->stride(), 1);
  for (auto [u, v] : {std::pair{100.0, 200.0}, {160.0, 239.0}, {0.0, 180.0}, {37.25, 151.5}, {300.5, 130.75}}) {
    GroundPos p;
    ASSERT_TRUE(g->to_ground(static_cast<float>(u), static_cast<float>(v), 0.f, p)) << u << "," << v;
    auto e = f->image_to_ground({u, v});
    ASSERT_TRUE(e);
    const double tol = 2e-3 * std::hypot(e->x, e->y) + 1e-4;  // bilinear between pixels
    EXPECT_NEAR(p.x, e->x, tol) << u << "," << v;
    EXPECT_NEAR(p.y, e->y, tol) << u << "," << v;
    // A point above the floor: the ray's point at that height projects back to (u, v).
    ASSERT_TRUE(g->to_ground(static_cast<float>(u), static_cast<float>(v), 0.11f, p));
    auto back = g->to_image({p.x, p.y, 0.11});
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->u, u, 0.05);
    EXPECT_NEAR(back->v, v, 0.05);
  }
  GroundPos p;
  EXPECT_FALSE(g->to_ground(160, 0, 0.f, p));   // above the horizon
  EXPECT_FALSE(g->to_ground(-1, 10, 0.f, p));
  EXPECT_FALSE(g->to_ground(320, 10, 0.f, p));
  EXPECT_FALSE(g->to_ground(std::nanf(""), 10, 0.f, p));
}

TEST(GroundModel, OmniAndSubsampledTables) {
  auto o = CameraModel::load(kOmni);
  ASSERT_TRUE(o);
  auto g = GroundModel::create(*o);
  ASSERT_TRUE(g);
  GroundPos p;
  ASSERT_TRUE(g->to_ground(159.5f, 59.5f, 0.f, p));  // 60 px up from the centre: 0.435 m forward
  EXPECT_NEAR(p.x, 0.435, 0.005);
  EXPECT_NEAR(p.y, 0.0, 0.005);
  // 4096 x 3072: one node every 3 pixels, still within a millimetre or so of the model.
  auto big = CameraModel::load(kFront);
  ASSERT_TRUE(big);
  auto bs = big->scaled_to(4096, 3072);
  ASSERT_TRUE(bs);
  auto gb = GroundModel::create(*bs);
  ASSERT_TRUE(gb);
  EXPECT_GT(gb->stride(), 1);
  for (auto [u, v] : {std::pair{1000.0, 2500.0}, {2048.0, 3000.0}, {3001.0, 2222.0}}) {
    ASSERT_TRUE(gb->to_ground(static_cast<float>(u), static_cast<float>(v), 0.f, p));
    auto e = bs->image_to_ground({u, v});
    ASSERT_TRUE(e);
    EXPECT_NEAR(p.x, e->x, 2e-3 * std::hypot(e->x, e->y) + 1e-3);
    EXPECT_NEAR(p.y, e->y, 2e-3 * std::hypot(e->x, e->y) + 1e-3);
  }
}

TEST(GroundModel, BallSizeFallsWithDistanceAndScalesWithResolution) {
  auto f = CameraModel::load(kFront);
  ASSERT_TRUE(f);
  auto g = GroundModel::create(*f);
  ASSERT_TRUE(g);
  const float near = g->sphere_radius_px(160, 220, 0.11f), mid = g->sphere_radius_px(160, 150, 0.11f),
              far = g->sphere_radius_px(160, 125, 0.11f);
  EXPECT_GT(near, mid);
  EXPECT_GT(mid, far);
  EXPECT_GT(far, 0.5f);
  EXPECT_EQ(g->sphere_radius_px(160, 10, 0.11f), 0.f);  // no ball above the horizon
  // A ball at 1 m straight ahead: about f * R / d pixels.
  GroundPos p;
  ASSERT_TRUE(g->to_ground(160, 150, 0.11f, p));
  const double d = std::hypot(p.x, 0.8 - 0.11);
  EXPECT_NEAR(mid, 160.6 * 0.11 / d, 0.15 * 160.6 * 0.11 / d);
  auto f2 = f->scaled_to(640, 480);
  ASSERT_TRUE(f2);
  auto g2 = GroundModel::create(*f2);
  ASSERT_TRUE(g2);
  EXPECT_NEAR(g2->sphere_radius_px(320.5f, 300.5f, 0.11f), 2 * mid, 0.05 * mid);
}

}  // namespace
