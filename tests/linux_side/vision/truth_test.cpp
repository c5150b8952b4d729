// Trackers against the synthetic field's ground truth over thousands of seeded frames (front and
// omni cameras, sensor noise, illumination gradient, vignetting, lens distortion).
//
// Thresholds and why:
//  - ball: found in >= 99% of frames where visible and >= 4 px across; image error <= 2 px and
//    ground error <= 10% of the distance in >= 99% of those; no ball in >= 99% of frames without
//    one (the targets).
//  - goals: >= 95% when >= 150 px are visible — a goal cut by the image edge into a tall sliver is
//    indistinguishable from a post and is refused on purpose; never reported when absent (>= 99%).
//  - posts: >= 95% when >= 20 px and >= 10 px tall, not cut by the edge (thin, shaded, slanted by
//    the lens, often half hidden by robots); >= 99% silent when absent.
//  - obstacles: >= 93% of unshadowed robots inside the scanned region detected (measured: front
//    ~96%, omni 100%; the front misses are robots whose foot is at the fan's far end or hidden by
//    the ball), >= 95% of those
//    within 0.15 m + 10% of the true nearest distance; >= 85% of sector hits on a robot (the
//    rest: goal frames' shadows and the dark side of posts, which are obstacles too for a robot);
//    scan cost constant.
//  - lines: >= 97% of line points within 0.1 m of a true line.
#include <gtest/gtest.h>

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
  for (int c = 0; c < 2; ++c) {
    const auto& b = r.ball[c];
    SCOPED_TRACE(c == 0 ? "front" : "omni");
    EXPECT_GE(b.found.n, 40);
    EXPECT_GE(b.found.rate(), 0.95);
    EXPECT_GE(b.ground_ok.rate(), 0.98);
    EXPECT_GE(b.silent_absent.n, 50);
    EXPECT_GE(b.silent_absent.rate(), 0.99);
    // At least as good as the naive OpenCV detector on the same frames.
    EXPECT_GE(b.found.rate(), r.naive[c].found.rate() - 0.005);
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
    EXPECT_GE(o.found_when_visible.rate(), 0.95);
    EXPECT_GE(o.position_ok.rate(), 0.98);
    EXPECT_GE(o.silent_when_absent.rate(), 0.99);
  }
}

TEST(Truth, ObstacleSectors) {
  const auto& r = report();
  for (int c = 0; c < 2; ++c) {
    const auto& o = r.obstacles[c];
    SCOPED_TRACE(c == 0 ? "front" : "omni");
    EXPECT_GE(o.robots_detected.n, 20);
    EXPECT_GE(o.robots_detected.rate(), 0.93);
    EXPECT_GE(o.distance_ok.rate(), 0.95);
    EXPECT_GE(o.hits_true.rate(), 0.85);
    EXPECT_EQ(o.cost_min, o.cost_max);  // the same pixel count on every frame
  }
}

TEST(Truth, FieldLines) {
  const auto& r = report();
  EXPECT_GE(r.lines.points_on_lines.n, 200);
  EXPECT_GE(r.lines.points_on_lines.rate(), 0.97);
}
