// Line points, straight-line grouping and the keeper's goal line on painted omni scenes.
#include <gtest/gtest.h>

#include <cmath>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/line_tracker.hpp"
#include "paint.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

namespace {
std::unique_ptr<LineTracker> make(std::string_view kind) {
  LineParams p;
  EXPECT_TRUE(line_params_for(kind, p));
  auto r = LineTracker::create(p, 320, 240, default_table(), nullptr);
  EXPECT_TRUE(r) << r.error().message;
  return std::move(*r);
}
}  // namespace

TEST(LineTracker, TwoStraightLinesAndAnArc) {
  auto t = make("lines_omni");
  Scene sc(320, 240, kField);
  segment(sc, 0, 60, 319, 60, 2, kLine);      // horizontal line 59.5 px above the centre
  segment(sc, 230, 0, 230, 239, 2, kLine);    // vertical line 70.5 px right of the centre
  // An arc (part of a circle) in the lower left.
  for (double a = 0; a < 1.6; a += 0.002) {
    const double x = 159.5 - 40 + 45 * std::cos(a + 1.7), y = 119.5 + 20 + 45 * std::sin(a + 1.7);
    disc(sc, x, y, 2, kLine);
  }
  auto out = std::make_unique<TrackOutput>();
  ASSERT_EQ(t->track(sc.view(), {}, {}, *out), TrackError::ok);
  const auto& ls = out->lines;
  ASSERT_GE(ls.n_lines, 2);
  // Image coordinates / 100 relative to the centre: normal form x cos a + y sin a = r.
  bool horiz = false, vert = false;
  for (int i = 0; i < ls.n_lines; ++i) {
    const auto& L = ls.lines[std::size_t(i)];
    const double nx = std::cos(L.angle_rad), ny = std::sin(L.angle_rad);
    if (std::fabs(ny + 1) < 0.03 && std::fabs(L.distance_m - 0.595) < 0.04) horiz = true;
    if (std::fabs(nx - 1) < 0.03 && std::fabs(L.distance_m - 0.705) < 0.04) vert = true;
  }
  EXPECT_TRUE(horiz);
  EXPECT_TRUE(vert);
  int straight = 0, curved = 0;
  for (int i = 0; i < ls.n_points; ++i) {
    straight += ls.points[std::size_t(i)].kind == LineKind::straight;
    curved += ls.points[std::size_t(i)].kind == LineKind::curved;
  }
  EXPECT_GT(straight, 40);
  EXPECT_GT(curved, 5);  // the arc's points are on no straight line
  EXPECT_EQ(ls.n_lines, 2);
  EXPECT_GT(out->object.pixels_visited, 1000u);
  EXPECT_EQ(out->object.pixels_visited, t->pixels_per_scan());
}

TEST(LineTracker, KeeperGoalLineHasGoalColourBeyond) {
  auto t = make("kgoal_omni");
  Scene sc(320, 240, kField);
  segment(sc, 0, 60, 319, 60, 2, kLine);     // goal line above the centre...
  rect(sc, 100, 0, 220, 50, kBlue);          // ...with the goal behind it
  segment(sc, 40, 0, 40, 239, 2, kLine);     // another line without goal beyond
  auto out = std::make_unique<TrackOutput>();
  ASSERT_EQ(t->track(sc.view(), {}, {}, *out), TrackError::ok);
  ASSERT_TRUE(out->object.found);
  EXPECT_NEAR(out->object.distance_m, 0.595, 0.04);
  EXPECT_NEAR(out->object.v, 60, 3);
  // Without the goal there is no goal line.
  Scene sc2(320, 240, kField);
  segment(sc2, 0, 60, 319, 60, 2, kLine);
  ASSERT_EQ(t->track(sc2.view(), {}, {}, *out), TrackError::ok);
  EXPECT_FALSE(out->object.found);
}

TEST(LineTracker, EmptyFieldHasNoLinesAndBadFramesAreErrors) {
  auto t = make("lines_omni");
  Scene sc(320, 240, kField);
  auto out = std::make_unique<TrackOutput>();
  ASSERT_EQ(t->track(sc.view(), {}, {}, *out), TrackError::ok);
  EXPECT_EQ(out->lines.n_points, 0);
  EXPECT_FALSE(out->object.found);
  Image im = sc.yuyv();
  ImageView v = im.view();
  v.size_bytes /= 2;
  EXPECT_EQ(t->track(v, {}, {}, *out), TrackError::truncated);
}
