// Synthetic field: determinism, ground truth consistent with the camera geometry and with the
// rendered pixels, ball visibility that varies over a run, buffer checks, sizes, config errors.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <vector>

#include "linux_side/sim/simulator.hpp"
#include "linux_side/sim/truth_json.hpp"

using namespace reflex;
using namespace reflex::sim;
using geometry::GroundPoint;
using geometry::ImagePoint;
using geometry::Vec3;

namespace {

const std::string kSim = REFLEX_SOURCE_DIR "/config/sim.yaml";
constexpr auto kDt = std::chrono::milliseconds(50);

// ideal: every camera effect off (config/sim.yaml switches them all on at realistic levels): the
// palette and the geometry alone, for the tests that check those pixel by pixel.
Simulator make(int w = 320, int h = 240, std::uint64_t seed = 7, bool ideal = false) {
  auto spec = load_sim(kSim);
  EXPECT_TRUE(spec) << spec.error().message;
  spec->seed = seed;
  if (ideal) spec->effects = EffectsSpec{};
  auto s = Simulator::load(*spec, kSim, w, h);
  EXPECT_TRUE(s) << s.error().message;
  return std::move(*s);
}

struct Pixel {
  int y, u, v;
};
Pixel at(const std::vector<std::uint8_t>& buf, int w, int u, int v) {
  const std::size_t i = (static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u)) * 2;
  const std::size_t pair = i & ~std::size_t{3};
  return Pixel{buf[i], buf[pair + 1], buf[pair + 3]};
}

TEST(Sim, SameSeedSameBytes) {
  Simulator a = make(), b = make();
  std::vector<std::uint8_t> fa(a.frame_bytes()), fb(b.frame_bytes());
  for (int f = 0; f < 60; ++f) {
    a.step(kDt);
    b.step(kDt);
    for (CameraId cam : {CameraId::front, CameraId::omni}) {
      ASSERT_EQ(a.render(cam, fa), RenderError::ok);
      ASSERT_EQ(b.render(cam, fb), RenderError::ok);
      ASSERT_EQ(fa, fb) << "frame " << f << " " << to_string(cam);
    }
    ASSERT_EQ(to_json(a.truth()), to_json(b.truth()));
  }
}

TEST(Sim, OtherSeedOtherWorld) {
  Simulator a = make(320, 240, 7), b = make(320, 240, 8);
  std::vector<std::uint8_t> fa(a.frame_bytes()), fb(b.frame_bytes());
  for (int f = 0; f < 20; ++f) a.step(kDt), b.step(kDt);
  ASSERT_EQ(a.render(CameraId::front, fa), RenderError::ok);
  ASSERT_EQ(b.render(CameraId::front, fb), RenderError::ok);
  EXPECT_NE(fa, fb);
  EXPECT_NE(a.truth().ball().world_x, b.truth().ball().world_x);
}

// Ball metres -> pixels with the camera model (the trackers' geometry) agrees with where the
// renderer drew it; the floor point under the ball maps back to the ball's metres.
TEST(Sim, BallTruthAgreesWithGeometryAndPixels) {
  Simulator sim = make();
  std::vector<std::uint8_t> buf(sim.frame_bytes());
  const auto& front = sim.camera(CameraId::front);
  const auto& omni = sim.camera(CameraId::omni);
  int checked_front = 0, checked_omni = 0;
  for (int f = 0; f < 700; ++f) {
    sim.step(kDt);
    ASSERT_EQ(sim.render(CameraId::front, buf), RenderError::ok);
    ASSERT_EQ(sim.render(CameraId::omni, buf), RenderError::ok);
    const ObjectTruth& b = sim.truth().ball();
    EXPECT_NEAR(b.distance_m, std::hypot(b.x_m, b.y_m), 1e-9);
    const CameraTruth& ft = b.in(CameraId::front);
    if (ft.visible) {
      ASSERT_TRUE(ft.centre_projects);
      auto p = front.point_to_image(Vec3{b.x_m, b.y_m, b.z_m});
      ASSERT_TRUE(p);
      EXPECT_NEAR(p->u, ft.centre.u, 1e-9);
      EXPECT_NEAR(p->v, ft.centre.v, 1e-9);
      // Fully in view, big enough, not occluded (pixel count close to the bbox's disc area).
      const auto& bb = ft.bbox;
      const bool inside = bb.x0 > 0 && bb.y0 > 0 && bb.x1 < sim.width() - 1 && bb.y1 < sim.height() - 1;
      if (inside && ft.pixels >= 30 && ft.pixels == ft.projected_pixels) {
        const double tol = std::max(1.0, 0.08 * std::max(bb.width(), bb.height()));
        EXPECT_NEAR(ft.centroid.u, ft.centre.u, tol) << "frame " << f;
        EXPECT_NEAR(ft.centroid.v, ft.centre.v, tol) << "frame " << f;
        ASSERT_TRUE(ft.contact_projects);
        auto g = front.image_to_ground(ft.contact);
        ASSERT_TRUE(g);
        EXPECT_NEAR(g->x, b.x_m, 1e-3 * b.distance_m + 1e-4);
        EXPECT_NEAR(g->y, b.y_m, 1e-3 * b.distance_m + 1e-4);
        ++checked_front;
      }
    }
    const CameraTruth& ot = b.in(CameraId::omni);
    if (ot.visible && ot.pixels >= 30 && ot.pixels == ot.projected_pixels) {
      const auto& bb = ot.bbox;
      const bool inside = bb.x0 > 0 && bb.y0 > 0 && bb.x1 < sim.width() - 1 && bb.y1 < sim.height() - 1;
      if (inside) {
        EXPECT_NEAR(ot.centroid.u, ot.centre.u, 1.0) << "frame " << f;
        EXPECT_NEAR(ot.centroid.v, ot.centre.v, 1.0) << "frame " << f;
        auto g = omni.image_to_ground(ot.centre);
        ASSERT_TRUE(g);
        EXPECT_NEAR(g->x, b.x_m, 1e-6);
        EXPECT_NEAR(g->y, b.y_m, 1e-6);
        ++checked_omni;
      }
    }
  }
  EXPECT_GT(checked_front, 30);
  EXPECT_GT(checked_omni, 5);
}

TEST(Sim, BallVisibilityVariesOverARun) {
  Simulator sim = make(160, 120);  // visibility hardly depends on the size; keeps the test short
  std::vector<std::uint8_t> buf(sim.frame_bytes());
  int front = 0, omni = 0, none = 0, transitions = 0;
  bool last = false;
  const int n = 1200;  // one simulated minute
  for (int f = 0; f < n; ++f) {
    sim.step(kDt);
    ASSERT_EQ(sim.render(CameraId::front, buf), RenderError::ok);
    ASSERT_EQ(sim.render(CameraId::omni, buf), RenderError::ok);
    const auto& b = sim.truth().ball();
    const bool fv = b.in(CameraId::front).visible, ov = b.in(CameraId::omni).visible;
    front += fv;
    omni += ov;
    none += !fv && !ov;
    transitions += f > 0 && fv != last;
    last = fv;
  }
  EXPECT_GT(front, n / 10);
  EXPECT_LT(front, n * 9 / 10);
  EXPECT_GT(omni, n / 100);
  EXPECT_LT(omni, n / 2);
  EXPECT_GT(none, n / 20);
  EXPECT_GT(transitions, 10);  // leaves and re-enters the view many times
}

TEST(Sim, ColoursAreTheClassicHues) {
  Simulator sim = make(320, 240, 7, true);
  std::vector<std::uint8_t> buf(sim.frame_bytes());
  int balls = 0;
  for (int f = 0; f < 600 && balls < 20; ++f) {
    sim.step(kDt);
    ASSERT_EQ(sim.render(CameraId::front, buf), RenderError::ok);
    const auto& ft = sim.truth().ball().in(CameraId::front);
    if (!ft.visible || ft.pixels < 100) continue;
    const Pixel p = at(buf, sim.width(), static_cast<int>(ft.centroid.u), static_cast<int>(ft.centroid.v));
    // Orange: V well above 128, U well below (phase between red and yellow).
    EXPECT_GT(p.v, 170) << f;
    EXPECT_LT(p.u, 110) << f;
    ++balls;
  }
  EXPECT_GT(balls, 5);
  // The carpet: green has both U and V below 128.
  ASSERT_EQ(sim.render(CameraId::omni, buf), RenderError::ok);
  int green = 0, total = 0;
  for (int v = 0; v < sim.height(); v += 8)
    for (int u = 0; u < sim.width(); u += 8) {
      const Pixel p = at(buf, sim.width(), u, v);
      green += p.u < 115 && p.v < 115 && p.y > 50 && p.y < 140;
      ++total;
    }
  EXPECT_GT(green, total / 3);
}

TEST(Sim, OmniLineSamplesLieOnWhitePixels) {
  Simulator sim = make(160, 120, 7, true);
  std::vector<std::uint8_t> buf(sim.frame_bytes());
  std::set<LineType> types;
  int frames_with_lines = 0;
  for (int f = 0; f < 500; ++f) {
    sim.step(kDt);
    ASSERT_EQ(sim.render(CameraId::omni, buf), RenderError::ok);
    const auto lines = sim.truth().line_samples();
    frames_with_lines += !lines.empty();
    for (const auto& l : lines) {
      types.insert(l.type);
      const Pixel p = at(buf, sim.width(), static_cast<int>(std::lround(l.omni.u)), static_cast<int>(std::lround(l.omni.v)));
      EXPECT_GT(p.y, 140) << "frame " << f;
      auto g = sim.camera(CameraId::omni).ground_to_image(GroundPoint{l.x_m, l.y_m});
      ASSERT_TRUE(g);
      EXPECT_NEAR(g->u, l.omni.u, 1e-9);
    }
  }
  EXPECT_GT(frames_with_lines, 30);
  EXPECT_GE(types.size(), 3u);
}

TEST(Sim, ObstacleTruthHasBearingAndDistance) {
  Simulator sim = make(160, 120);
  std::vector<std::uint8_t> buf(sim.frame_bytes());
  int dark = 0, checked = 0;
  for (int f = 0; f < 500; ++f) {
    sim.step(kDt);
    ASSERT_EQ(sim.render(CameraId::omni, buf), RenderError::ok);
    for (const auto& o : sim.truth().all()) {
      if (o.kind != ObjectKind::robot) continue;
      EXPECT_NEAR(o.nearest_m, o.distance_m - sim.spec().robot_radius, 1e-9);
      EXPECT_NEAR(o.bearing_rad, std::atan2(o.y_m, o.x_m), 1e-12);
      if (!o.in(CameraId::omni).visible) continue;
      // A point just inside the robot's nearest edge, on its bearing, is dark in the image.
      const double d = o.nearest_m + 0.03;
      auto p = sim.camera(CameraId::omni).ground_to_image(GroundPoint{d * std::cos(o.bearing_rad), d * std::sin(o.bearing_rad)});
      if (!p || !sim.camera(CameraId::omni).in_image(*p)) continue;
      const Pixel px = at(buf, sim.width(), static_cast<int>(std::lround(p->u)), static_cast<int>(std::lround(p->v)));
      dark += px.y < 60;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
  EXPECT_GE(dark, checked * 95 / 100);  // the ball may lie in front of a robot now and then
}

TEST(Sim, TooSmallBufferFailsCleanly) {
  Simulator sim = make();
  std::vector<std::uint8_t> buf(sim.frame_bytes() - 1, 0xAB);
  sim.step(kDt);
  EXPECT_EQ(sim.render(CameraId::front, buf), RenderError::buffer_too_small);
  EXPECT_EQ(sim.render(CameraId::omni, std::span<std::uint8_t>{}), RenderError::buffer_too_small);
  for (auto b : buf) ASSERT_EQ(b, 0xAB);
  std::vector<std::uint8_t> full(sim.frame_bytes());
  EXPECT_EQ(sim.render(CameraId::front, full, 100), RenderError::bad_stride);
}

TEST(Sim, StrideLeavesPaddingAlone) {
  Simulator sim = make();
  const std::size_t row = 640, stride = 700;
  std::vector<std::uint8_t> buf(stride * 239 + row, 0xCD), tight(sim.frame_bytes());
  sim.step(kDt);
  ASSERT_EQ(sim.render(CameraId::front, buf, stride), RenderError::ok);
  ASSERT_EQ(sim.render(CameraId::front, tight), RenderError::ok);
  for (std::size_t v = 0; v < 240; ++v) {
    ASSERT_TRUE(std::equal(tight.begin() + static_cast<long>(v * row), tight.begin() + static_cast<long>((v + 1) * row),
                           buf.begin() + static_cast<long>(v * stride)));
    if (v < 239) {
      for (std::size_t k = row; k < stride; ++k) ASSERT_EQ(buf[v * stride + k], 0xCD);
    }
  }
}

TEST(Sim, SizesUpTo1280x960) {
  for (auto [w, h] : {std::pair{160, 120}, std::pair{640, 480}, std::pair{1280, 960}}) {
    Simulator sim = make(w, h);
    EXPECT_EQ(sim.width(), w);
    EXPECT_EQ(sim.camera(CameraId::front).width(), w);
    std::vector<std::uint8_t> buf(sim.frame_bytes());
    for (int f = 0; f < 3; ++f) {
      sim.step(kDt);
      ASSERT_EQ(sim.render(CameraId::front, buf), RenderError::ok);
      ASSERT_EQ(sim.render(CameraId::omni, buf), RenderError::ok);
    }
  }
  auto spec = load_sim(kSim);
  ASSERT_TRUE(spec);
  for (auto [w, h] : {std::pair{1282, 960}, std::pair{1280, 962}, std::pair{321, 240}, std::pair{320, 200}}) {
    auto s = Simulator::load(*spec, kSim, w, h);
    ASSERT_FALSE(s) << w << "x" << h;
    EXPECT_FALSE(s.error().message.empty());
  }
}

TEST(Sim, TheBallLooksBiggerAtHigherResolution) {
  Simulator a = make(320, 240), b = make(640, 480);
  std::vector<std::uint8_t> fa(a.frame_bytes()), fb(b.frame_bytes());
  int compared = 0;
  for (int f = 0; f < 250; ++f) {
    a.step(kDt);
    b.step(kDt);
    ASSERT_EQ(a.render(CameraId::front, fa), RenderError::ok);
    ASSERT_EQ(b.render(CameraId::front, fb), RenderError::ok);
    const auto& ta = a.truth().ball().in(CameraId::front);
    const auto& tb = b.truth().ball().in(CameraId::front);
    if (ta.pixels < 50) continue;
    EXPECT_NEAR(static_cast<double>(tb.pixels) / ta.pixels, 4.0, 0.8);
    EXPECT_NEAR((tb.centre.u + 0.5) / 2 - 0.5, ta.centre.u, 1e-6);
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

std::string temp_file(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("reflex_sim_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(SimConfig, ErrorsNameFileLineAndKey) {
  const auto field = temp_file("field.yaml", "field:\n  length: 18\n  width: -3\n");
  auto f = load_field(field);
  ASSERT_FALSE(f);
  EXPECT_NE(f.error().message.find(field + ":3: field.width"), std::string::npos) << f.error().message;
  std::filesystem::remove(field);

  const auto sim = temp_file("sim.yaml", "sim:\n  seed: 1\n  robots: 12\n");
  auto s = load_sim(sim);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find(sim + ":3: sim.robots"), std::string::npos) << s.error().message;
  std::filesystem::remove(sim);

  const auto fx = temp_file("fx.yaml", "sim:\n  seed: 1\neffects:\n  noise_sigma: lots\n");
  auto e = load_sim(fx);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find(fx + ":4: effects.noise_sigma"), std::string::npos) << e.error().message;
  std::filesystem::remove(fx);

  auto missing = Simulator::load("/nonexistent/sim.yaml", 320, 240);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("/nonexistent/sim.yaml"), std::string::npos);
}

TEST(SimConfig, EffectsChangeTheImageButNotTheTruth) {
  auto spec = load_sim(kSim);
  ASSERT_TRUE(spec);
  SimSpec clean = *spec;
  clean.effects = EffectsSpec{};
  // config/sim.yaml has motion blur on; the same without it differs while the robot turns.
  ASSERT_GT(spec->effects.motion_blur, 0.0);
  SimSpec blurry = *spec;
  blurry.effects.motion_blur = 0.0;
  auto a = Simulator::load(clean, kSim, 320, 240);
  auto b = Simulator::load(*spec, kSim, 320, 240);
  auto c = Simulator::load(blurry, kSim, 320, 240);
  ASSERT_TRUE(a && b && c);
  std::vector<std::uint8_t> fa(a->frame_bytes()), fb(fa.size()), fc(fa.size());
  bool blur_differs = false;
  for (int f = 0; f < 100; ++f) {
    a->step(kDt), b->step(kDt), c->step(kDt);
    ASSERT_EQ(a->render(CameraId::front, fa), RenderError::ok);
    ASSERT_EQ(b->render(CameraId::front, fb), RenderError::ok);
    ASSERT_EQ(c->render(CameraId::front, fc), RenderError::ok);
    EXPECT_NE(fa, fb);
    blur_differs = blur_differs || fb != fc;
    EXPECT_EQ(a->truth().ball().in(CameraId::front).pixels, b->truth().ball().in(CameraId::front).pixels);
  }
  EXPECT_TRUE(blur_differs);
}

}  // namespace
