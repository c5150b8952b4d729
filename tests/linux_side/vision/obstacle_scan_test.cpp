// Obstacle scans: constant cost whatever the scene, nearest obstacle per sector, frame checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "paint.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

namespace {
// min_width < 0: the kind's default (a partner pixel across each ray); the distance tests use 0
// (the width check reports a round obstacle where it is min_width wide, a pixel or two late).
std::unique_ptr<ObstacleScan> make(std::string_view kind, int w = 320, int h = 240, float min_width = 0) {
  ScanParams p;
  EXPECT_TRUE(scan_params_for(kind, p));
  if (min_width >= 0) p.min_width = min_width;
  auto r = ObstacleScan::create(p, w, h, default_table(), nullptr);
  EXPECT_TRUE(r) << r.error().message;
  return std::move(*r);
}
}  // namespace

TEST(ObstacleScan, CostIsTheSameForEveryScene) {
  for (auto kind : {"obstacles_front", "obstacles_omni"}) {
    auto s = make(kind, 320, 240, -1);
    EXPECT_LE(s->pixels_per_scan(), s->cost_bound()) << kind;
    EXPECT_GT(s->pixels_per_scan(), s->cost_bound() / 2) << kind;
    std::mt19937 rng(42);
    std::vector<std::uint32_t> costs;
    for (int scene = 0; scene < 30; ++scene) {
      Scene sc(320, 240, kField);
      std::uniform_real_distribution<double> X(0, 320), Y(0, 240), R(3, 40);
      const int n = scene % 10;  // 0..9 obstacles
      for (int i = 0; i < n; ++i) disc(sc, X(rng), Y(rng), R(rng), kBlack);
      if (scene == 29) sc = Scene(320, 240, kBlack);  // all obstacle
      ObstacleScanResult out;
      ObjectResult sum;
      ASSERT_EQ(s->scan(sc.view(), FrameInfo{std::uint64_t(scene), {}}, out, sum), TrackError::ok);
      costs.push_back(sum.pixels_visited);
      if (n == 0 && scene != 29) {
        EXPECT_FALSE(sum.found);
      }
    }
    for (auto c : costs) EXPECT_EQ(c, s->pixels_per_scan()) << kind;
  }
}

TEST(ObstacleScan, NearestObstaclePerSector) {
  auto s = make("obstacles_omni");
  Scene sc(320, 240, kField);
  // Centre (159.5, 119.5). Obstacle straight up (image angle 0) at radius ~60 px, a farther one
  // in the same sector at ~100 px, and one to the right (90 deg) at ~40 px.
  disc(sc, 159.5, 119.5 - 65, 6, kBlack);
  disc(sc, 159.5 + 3, 119.5 - 100, 6, kBlack);
  disc(sc, 159.5 + 45, 119.5, 6, kBlack);
  ObstacleScanResult out;
  ObjectResult sum;
  ASSERT_EQ(s->scan(sc.view(), {}, out, sum), TrackError::ok);
  ASSERT_EQ(out.n_sectors, 16);
  // Sectors of 22.5 deg from -180: angle 0 is the start of sector 8, angle 90 of sector 12;
  // rays at sector edges belong to the sector they start.
  int found = 0;
  for (int i = 0; i < out.n_sectors; ++i) found += out.sectors[std::size_t(i)].found;
  EXPECT_GE(found, 2);
  EXPECT_LE(found, 4);  // each disc spans at most two sectors
  const auto& up = out.sectors[8].found ? out.sectors[8] : out.sectors[7];
  ASSERT_TRUE(up.found);
  EXPECT_NEAR(up.distance_m, 59, 2);  // pixels without geometry: the near disc's edge
  const auto& right = out.sectors[12].found ? out.sectors[12] : out.sectors[11];
  ASSERT_TRUE(right.found);
  EXPECT_NEAR(right.distance_m, 39, 2);
  EXPECT_TRUE(sum.found);
  EXPECT_NEAR(sum.distance_m, 39, 2);
}

TEST(ObstacleScan, NoiseShorterThanMinRunIsIgnored) {
  auto s = make("obstacles_front");
  Scene sc(320, 240, kField);
  for (int y = 0; y < 240; y += 3)
    for (int x = 0; x < 320; x += 3) put(sc, x, y, kBlack);  // isolated dark pixels
  ObstacleScanResult out;
  ObjectResult sum;
  ASSERT_EQ(s->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_FALSE(sum.found);
}

TEST(ObstacleScan, ThinDarkLineAlongARayIsNoObstacle) {
  // A carpet seam or a shadow's edge running outwards from the robot: two pixels wide, along the
  // rays near image up. With the width check it is nothing; without it, a hit.
  Scene sc(320, 240, kField);
  for (int y = 0; y < 120; ++y) put(sc, 160, y, kBlack), put(sc, 161, y, kBlack);  // one YUYV pair
  ObstacleScanResult out;
  ObjectResult sum;
  auto with = make("obstacles_omni", 320, 240, -1);
  ASSERT_GT(with->params().min_width, 0.f);
  ASSERT_EQ(with->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_FALSE(sum.found);
  EXPECT_EQ(sum.pixels_visited, with->pixels_per_scan());
  auto without = make("obstacles_omni");
  ASSERT_EQ(without->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_TRUE(sum.found);
  // A real obstacle still is one with the width check.
  disc(sc, 159.5 + 45, 119.5, 6, kBlack);
  ASSERT_EQ(with->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_TRUE(sum.found);
  EXPECT_NEAR(sum.distance_m, 39, 4);
}

TEST(ObstacleScan, BadFramesAndParameters) {
  auto s = make("obstacles_front");
  Image im = Scene(320, 240, kField).yuyv();
  ObstacleScanResult out;
  ObjectResult sum;
  ImageView v = im.view();
  v.size_bytes = 1000;
  EXPECT_EQ(s->scan(v, {}, out, sum), TrackError::truncated);
  v = im.view();
  v.height = 200;
  EXPECT_EQ(s->scan(v, {}, out, sum), TrackError::wrong_size);
  v = im.view();
  v.format = PixelFormat::gray8;
  EXPECT_EQ(s->scan(v, {}, out, sum), TrackError::bad_format);
  ScanParams p;
  p.rays = 50;
  p.sectors = 16;
  EXPECT_FALSE(ObstacleScan::create(p, 320, 240, default_table(), nullptr));
  p.sectors = 40;
  p.rays = 80;
  EXPECT_FALSE(ObstacleScan::create(p, 320, 240, default_table(), nullptr));
}

// The carpet in a soft shadow (darker, paler: outside the calibrated field box, inside the scan's
// free margin) under sensor noise is free; a black robot in it is still an obstacle. Without the
// margin the shadow is one.
TEST(ObstacleScan, ShadowedNoisyCarpetIsFreeARobotIsNot) {
  Scene sc(320, 240, kField);
  disc(sc, 159.5, 119.5, 70, Yuv{25, 119, 112});  // M 18, the carpet's phase; Y below the field's 30
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, 8);
  auto clamp8 = [](double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); };
  for (auto& p : sc.px) p = Yuv{clamp8(p.y + n(rng)), clamp8(p.u + 0.75 * n(rng)), clamp8(p.v + 0.75 * n(rng))};
  ObstacleScanResult out;
  ObjectResult sum;
  auto s = make("obstacles_omni", 320, 240, -1);
  ASSERT_EQ(s->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_FALSE(sum.found) << "hit at " << sum.distance_m << " px";
  ScanParams p;
  ASSERT_TRUE(scan_params_for("obstacles_omni", p));
  p.free_margin_y = p.free_margin_m = p.free_margin_p_deg = 0;
  auto strict = ObstacleScan::create(p, 320, 240, default_table(), nullptr);
  ASSERT_TRUE(strict);
  ASSERT_EQ((*strict)->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_TRUE(sum.found);
  disc(sc, 159.5 + 50, 119.5, 9, kBlack);
  ASSERT_EQ(s->scan(sc.view(), {}, out, sum), TrackError::ok);
  ASSERT_TRUE(sum.found);
  EXPECT_NEAR(sum.distance_m, 41, 4);
}

// The self mask's rim (body and carpet blended, two pixels) is not scanned: mask_margin.
TEST(ObstacleScan, SelfMaskRimIsNotAnObstacle) {
  Scene sc(320, 240, kField);
  disc(sc, 159.5, 119.5, 32, kBlack);  // our body and a two-pixel dark rim around the mask
  std::vector<std::uint8_t> mask(320 * 240, 0);
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) mask[std::size_t(y * 320 + x)] = std::hypot(x - 159.5, y - 119.5) <= 30 ? 255 : 0;
  ScanParams p;
  ASSERT_TRUE(scan_params_for("obstacles_omni", p));
  p.min_run = 0;  // two pixels make a hit
  p.r_min = 0;
  ObstacleScanResult out;
  ObjectResult sum;
  auto with = ObstacleScan::create(p, 320, 240, default_table(), nullptr, mask);
  ASSERT_TRUE(with) << with.error().message;
  ASSERT_EQ((*with)->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_FALSE(sum.found);
  p.mask_margin = 0;
  auto without = ObstacleScan::create(p, 320, 240, default_table(), nullptr, mask);
  ASSERT_TRUE(without);
  ASSERT_EQ((*without)->scan(sc.view(), {}, out, sum), TrackError::ok);
  EXPECT_TRUE(sum.found);
  p.mask_margin = 0.5f;
  EXPECT_FALSE(ObstacleScan::create(p, 320, 240, default_table(), nullptr, mask));
  p.mask_margin = 0;
  p.free_margin_p_deg = 120;
  EXPECT_FALSE(ObstacleScan::create(p, 320, 240, default_table(), nullptr, mask));
}
