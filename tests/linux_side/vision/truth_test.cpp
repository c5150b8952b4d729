// Trackers against the synthetic field's ground truth over 2400 seeded frames per camera (front
// and omni), scored by the robot's own pipeline (sim_eval), on the camera of config/sim.yaml:
// every effect on at realistic levels (shading, highlights, ball texture, carpet seams, white
// balance, motion blur, noise with chroma specks, own body, floor clutter) and the colour files
// calibrated for it (a calibration belongs to its camera: the same files on an effect-free camera
// are not meant to hold).
//
// Asserted where the trackers stand today (measured in brackets), with a margin for the seeds:
//  - ball: found at the right place when visible, front >= 96% (97.2%), omni >= 97% (100%), front
//    balls farther than 6 m >= 85% (87.9%); nothing reported without a ball >= 99% (99.8%, 100%);
//    at least the naive OpenCV detector's found rate (96.2%; 84.5% beyond 6 m) and never more
//    false balls than it (it reports a ball in 97% of ball-free front frames); ground error <= 10%
//    of the distance >= 98% (99.7%); the pixel cap never hit. The sweep targets (>= 95% on
//    every row at 320x240 and 640x480 with sigma up to 16, never behind the naive detector) are
//    not all met: see linux_side/vision/README.md.
//  - goals and posts: never reported when absent (100%), centre inside the truth's box >= 93%;
//    found when clearly visible >= 90% for the goals (blue 95.9%, yellow 97.4%), >= 50% / 75% for
//    the blue / yellow post (60.0%, 87.0%: posts are 2-6 px wide; the blue one is open work).
//  - obstacles: robots in range detected >= 95% (98.4% front, 99.3% omni), distance within
//    0.15 m + 10% >= 95% (98.1%, 100%); sector hits on a robot, goal or post (or behind a robot)
//    >= 90% (95.9%, 98.1%); frames with nothing in range and no hit >= 97% (98.4%, 99.6%); scan
//    cost constant.
//  - lines: >= 97% of line points within 0.1 m of a true line (98.8%).
#include <gtest/gtest.h>

#include <optional>

#include "linux_side/vision/tool/sim_eval.hpp"

using namespace reflex::vision;

namespace {
const eval::Report& report() {
  static const eval::Report r = [] {
    eval::Options o;
    o.seeds = {11, 12, 13, 14};
    o.frames = 600;  // 2400 frames per camera (~25 s under ASan)
    auto res = eval::run(o);
    if (!res) {
      ADD_FAILURE() << res.error().message;
      return eval::Report{};
    }
    std::printf("%s", eval::to_table(*res).c_str());
    return *res;
  }();
  return r;
}
}  // namespace

TEST(Truth, BallFrontAndOmni) {
  const auto& r = report();
  ASSERT_GT(r.frames, 0);
  const double floor[2] = {0.96, 0.97};  // front, omni
  for (int c = 0; c < 2; ++c) {
    const auto& b = r.ball[c];
    SCOPED_TRACE(c == 0 ? "front" : "omni");
    EXPECT_GE(b.found.n, 40);
    EXPECT_GE(b.found.rate(), floor[c]);
    EXPECT_GE(b.ground_ok.rate(), 0.98);
    EXPECT_GE(b.silent_absent.n, 50);
    EXPECT_GE(b.silent_absent.rate(), 0.99);
    EXPECT_GE(b.found.rate(), r.naive[c].found.rate());
    if (c == 0) {
      EXPECT_GE(b.found_far.n, 100);
      EXPECT_GE(b.found_far.rate(), 0.85);
      EXPECT_GE(b.found_far.rate(), r.naive[c].found_far.rate());
    }
    EXPECT_GE(b.silent_absent.rate(), r.naive[c].silent_absent.rate());
    EXPECT_EQ(b.budget_hits, 0);
  }
}

TEST(Truth, GoalsAndPosts) {
  const auto& r = report();
  ASSERT_EQ(r.objects.size(), 4u);
  for (const auto& o : r.objects) {
    SCOPED_TRACE(o.name);
    EXPECT_GE(o.found_when_visible.n, 30);
    const double floor = o.name == "blue_post" ? 0.50 : o.name == "yellow_post" ? 0.75 : 0.90;
    EXPECT_GE(o.found_when_visible.rate(), floor);
    EXPECT_GE(o.position_ok.rate(), 0.93);
    EXPECT_GE(o.silent_when_absent.rate(), 0.99);
  }
}

TEST(Truth, ObstacleSectors) {
  const auto& r = report();
  for (int c = 0; c < 2; ++c) {
    const auto& o = r.obstacles[c];
    SCOPED_TRACE(c == 0 ? "front" : "omni");
    EXPECT_GE(o.robots_detected.n, 20);
    EXPECT_GE(o.robots_detected.rate(), 0.95);
    EXPECT_GE(o.distance_ok.rate(), 0.95);
    EXPECT_GE(o.hits_true.n, 200);
    EXPECT_GE(o.hits_true.rate(), 0.90);
    EXPECT_GE(o.frames_clear.n, 200);
    EXPECT_GE(o.frames_clear.rate(), 0.97);
    EXPECT_EQ(o.cost_min, o.cost_max);  // the same pixel count on every frame
  }
}

TEST(Truth, FieldLines) {
  const auto& r = report();
  EXPECT_GE(r.lines.points_on_lines.n, 200);
  EXPECT_GE(r.lines.points_on_lines.rate(), 0.97);
}
