// Ball detector on painted scenes (no camera geometry: sizes judged against the frame): how the
// fine looks end, and blobs that our own robot's pixels cross.
#include <gtest/gtest.h>

#include <vector>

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
