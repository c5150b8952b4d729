// Ball detector on painted scenes: how the fine looks end, blobs that our own robot's pixels cross
// (no camera geometry: sizes judged against the frame), and the search range (the front camera's).
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "linux_side/geometry/camera_model.hpp"
#include "linux_side/vision/ball_detector.hpp"
#include "paint.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

namespace {
std::unique_ptr<BallDetector> make(const BallParams& p, std::span<const std::uint8_t> mask = {}) {
  auto d = BallDetector::create(p, 320, 240, default_table(), nullptr, mask);
  EXPECT_TRUE(d) << d.error().message;
  return d ? std::move(*d) : nullptr;
}

BallParams front() {
  BallParams p;
  EXPECT_TRUE(ball_params_for("ball_front", p));
  return p;
}

ObjectResult find(BallDetector& d, Scene& im) {
  ObjectResult res;
  TrackerState next;
  EXPECT_EQ(d.find(im.view(), FrameInfo{1, {}}, TrackerState{}, res, next), TrackError::ok);
  return res;
}
}  // namespace

// Two balls of the same size: both get a fine look unless the first scores enough_score; then the
// second is not looked at (fewer pixels read, nothing counted as rejected) and the answer is the same.
TEST(BallDetector, ACandidateScoringEnoughEndsTheSearch) {
  Scene im = filled(320, 240, kField);
  disc(im, 90, 120, 9, kBall);
  disc(im, 230, 120, 9, kBall);
  BallParams all = front();
  all.enough_score = 2.f;
  auto every = make(all);
  auto early = make(front());
  ASSERT_TRUE(every && early);
  const ObjectResult a = find(*every, im), b = find(*early, im);
  ASSERT_TRUE(a.found);
  ASSERT_TRUE(b.found);
  EXPECT_GE(b.confidence, front().enough_score);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.regions_rejected, 1u);  // the second ball, looked at and not better
  EXPECT_EQ(b.regions_rejected, 0u);
  EXPECT_LT(b.pixels_visited, a.pixels_visited);
}

// A strip of our own robot (a mirror support) across the ball: the blob grows across it, the
// masked pixels do not count, and the circle is the whole ball's.
TEST(BallDetector, BlobGrowsAcrossOurOwnRobot) {
  Scene im = filled(320, 240, kField);
  disc(im, 160, 120, 12, kBall);
  std::vector<std::uint8_t> mask(320 * 240, 0);
  for (int y = 0; y < 240; ++y)
    for (int x = 157; x <= 162; ++x) mask[static_cast<std::size_t>(y * 320 + x)] = 1;
  for (int y = 0; y < 240; ++y)
    for (int x = 157; x <= 162; ++x) put(im, x, y, kBlack);
  auto d = make(front(), mask);
  ASSERT_TRUE(d);
  const ObjectResult r = find(*d, im);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.u, 160, 1.0);
  EXPECT_NEAR(r.v, 120, 1.0);
  EXPECT_NEAR(r.bw, 25, 3);  // 2 r + 1
  // Both halves in the blob (one half alone is ~180 px): the disc less the strip is ~310 px.
  EXPECT_GE(r.area, 230u);
}

// max_distance_m: the grid searches the cells whose centres are in range; a ball found there whose
// centre lies beyond the range is not reported either.
TEST(BallDetector, NoBallIsReportedBeyondTheRange) {
  const char* src = std::getenv("REFLEX_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  auto cam = reflex::geometry::CameraModel::load(std::string(src) + "/config/cameras/front.yaml");
  ASSERT_TRUE(cam) << cam.error().message;
  auto ground = GroundModel::create(*cam);
  ASSERT_TRUE(ground) << ground.error().message;
  const auto at = ground->to_image({5.0, 0.0, 0.11});  // a ball 5 m straight ahead
  ASSERT_TRUE(at);
  const double r = ground->sphere_radius_px(static_cast<float>(at->u), static_cast<float>(at->v), 0.11f);
  ASSERT_GT(r, 2.0);
  Scene im = filled(320, 240, kField);
  disc(im, at->u, at->v, r, kBall);
  auto find_with = [&](float range) {
    BallParams p = front();
    p.max_distance_m = range;
    auto d = BallDetector::create(p, 320, 240, default_table(), &*ground, {});
    EXPECT_TRUE(d);
    return d ? find(**d, im) : ObjectResult{};
  };
  const ObjectResult in = find_with(5.3f), beyond = find_with(4.95f);
  ASSERT_TRUE(in.found);
  EXPECT_NEAR(in.distance_m, 5.0, 0.25);
  EXPECT_FALSE(beyond.found);  // its foot's cells are searched, its centre is 5 m away
  EXPECT_GE(beyond.regions_rejected, 1u);
}
