// Region-growing tracker on painted scenes: finds, refuses, costs, frame checks, no allocation.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/region_tracker.hpp"
#include "linux_side/vision/tracker_registry.hpp"
#include "paint.hpp"
#include "tests/support/alloc_counter.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

// Count heap allocations made by this test binary (operator new is replaceable).
REFLEX_TEST_COUNT_ALLOCATIONS();

namespace {
// The ball has its own detector now (ball_detector.hpp); the region tracker's mechanics are tested
// here on a round region of the ball colour lying on the carpet (what "ball_front" used to be).
RegionParams disc_params() {
  const ClassMask grass = static_cast<ClassMask>(bit(ColourClass::field) | bit(ColourClass::line));
  RegionParams p;
  p.kind = "disc";
  p.target = ColourClass::ball;
  p.candidate_step = 2;
  p.min_area = 4;
  p.min_aspect = 0.4f;
  p.max_aspect = 2.5f;
  p.min_fill = 0.45f;
  p.surround = static_cast<ClassMask>(grass | bit(ColourClass::obstacle) | bit(ColourClass::blue) | bit(ColourClass::yellow));
  p.min_surround = 0.6f;
  p.must_surround = grass;
  p.min_must = 0.1f;
  p.aspect_free_when_cut = true;
  return p;
}

std::unique_ptr<RegionTracker> make(std::string_view kind, int w = 320, int h = 240) {
  RegionParams p;
  if (kind == "disc") {
    p = disc_params();
  } else {
    EXPECT_TRUE(region_params_for(kind, p));
  }
  auto r = RegionTracker::create(p, w, h, default_table(), nullptr);
  EXPECT_TRUE(r);
  return std::move(*r);
}
}  // namespace

TEST(RegionTracker, FindsBallAtManyPositionsAndSizes) {
  auto t = make("disc");
  for (double r : {2.0, 3.0, 6.0, 15.0}) {
    for (double cx : {10.5, 100.0, 160.0, 301.0}) {
      for (double cy : {12.0, 120.0, 200.5}) {
        if (cx - r < 0 || cy - r < 0) continue;  // clipped by the image edge: centroid is not the centre
        Scene im = filled(320, 240, kField);
        disc(im, cx, cy, r, kBall);
        ObjectResult res;
        TrackerState st;
        ASSERT_EQ(t->find(im.view(), FrameInfo{7, {}}, TrackerState{}, res, st), TrackError::ok);
        ASSERT_TRUE(res.found) << "r=" << r << " at " << cx << "," << cy;
        EXPECT_NEAR(res.u, cx, 0.8);
        EXPECT_NEAR(res.v, cy, 0.8);
        EXPECT_EQ(res.frame.sequence, 7u);
        EXPECT_TRUE(st.known);
        EXPECT_GT(res.confidence, 0.3f);
      }
    }
  }
}

TEST(RegionTracker, AbsentBallIsAFullGridScan) {
  auto t = make("disc");
  Scene im = filled(320, 240, kField);
  segment(im, 0, 100, 319, 100, 2, kLine);
  ObjectResult res;
  TrackerState st;
  ASSERT_EQ(t->find(im.view(), {}, TrackerState{}, res, st), TrackError::ok);
  EXPECT_FALSE(res.found);
  EXPECT_EQ(res.pixels_visited, 160u * 120u);  // step 2: every grid point exactly once
  EXPECT_EQ(st.misses, 1u);
}

TEST(RegionTracker, LastPositionMakesTheSearchCheaper) {
  auto t = make("disc");
  Scene im = filled(320, 240, kField);
  disc(im, 40, 40, 5, kBall);
  ObjectResult cold, warm;
  TrackerState s1, s2;
  ASSERT_EQ(t->find(im.view(), {}, TrackerState{}, cold, s1), TrackError::ok);
  ASSERT_TRUE(cold.found);
  ASSERT_EQ(t->find(im.view(), {}, s1, warm, s2), TrackError::ok);
  ASSERT_TRUE(warm.found);
  EXPECT_LT(warm.pixels_visited * 10, cold.pixels_visited);
}

TEST(RegionTracker, RefusedCandidateIsSkippedAndSearchGoesOn) {
  auto t = make("disc");
  Scene im = filled(320, 240, kField);
  rect(im, 140, 100, 180, 140, kBlack);  // a robot...
  disc(im, 160, 120, 6, kBall);          // ...with an orange marker: not surrounded by field
  rect(im, 20, 20, 200, 24, kBall);      // a long orange stripe: fails aspect/fill
  disc(im, 280, 200, 5, kBall);          // the real ball
  ObjectResult res;
  TrackerState st;
  ASSERT_EQ(t->find(im.view(), {}, TrackerState{}, res, st), TrackError::ok);
  ASSERT_TRUE(res.found);
  EXPECT_NEAR(res.u, 280, 1);
  EXPECT_NEAR(res.v, 200, 1);
  EXPECT_EQ(res.regions_rejected, 2u);
}

TEST(RegionTracker, TinySpecksAreNotBalls) {
  auto t = make("disc");
  Scene im = filled(320, 240, kField);
  for (int i = 0; i < 40; ++i) { put(im, 7 * i + 3, 5 * i + 2, kBall); put(im, 7 * i + 4, 5 * i + 2, kBall); }
  ObjectResult res;
  TrackerState st;
  ASSERT_EQ(t->find(im.view(), {}, TrackerState{}, res, st), TrackError::ok);
  EXPECT_FALSE(res.found);
}

TEST(RegionTracker, GoalTouchesFieldAndPostIsTallAndThin) {
  auto goal = make("blue_goal");
  auto post = make("yellow_post");
  Scene im = filled(320, 240, kField);
  rect(im, 0, 0, 319, 40, kGrey);           // background above the field
  rect(im, 100, 30, 220, 80, kBlue);        // goal mouth standing on the field
  rect(im, 20, 10, 27, 80, kYellow);        // post
  rect(im, 260, 100, 300, 110, kYellow);    // a flat yellow patch: not a post
  ObjectResult g, p;
  TrackerState s;
  ASSERT_EQ(goal->find(im.view(), {}, TrackerState{}, g, s), TrackError::ok);
  ASSERT_TRUE(g.found);
  EXPECT_NEAR(g.bx, 100, 1);
  EXPECT_NEAR(g.bw, 121, 2);
  ASSERT_EQ(post->find(im.view(), {}, TrackerState{}, p, s), TrackError::ok);
  ASSERT_TRUE(p.found);
  EXPECT_NEAR(p.u, 23.5, 0.6);
  EXPECT_NEAR(p.bh, 71, 1);  // rows are not subsampled (2x2 block means: an edge row may blend)
  // A blue block floating in grey (not on the field) is no goal.
  Scene im2 = filled(320, 240, kGrey);
  rect(im2, 100, 30, 220, 80, kBlue);
  ASSERT_EQ(goal->find(im2.view(), {}, TrackerState{}, g, s), TrackError::ok);
  EXPECT_FALSE(g.found);
}

TEST(RegionTracker, BadFramesAreErrorsNotReads) {
  auto t = make("disc");
  Scene im = filled(320, 240, kField);
  ObjectResult res;
  TrackerState st;
  Image img = im.yuyv();
  ImageView v = img.view();
  v.size_bytes -= 1;  // truncated by one byte
  EXPECT_EQ(t->find(v, {}, TrackerState{}, res, st), TrackError::truncated);
  v = img.view();
  v.width = 640;
  v.height = 480;
  v.stride = 1280;
  EXPECT_EQ(t->find(v, {}, TrackerState{}, res, st), TrackError::wrong_size);
  v = img.view();
  v.format = PixelFormat::unknown;
  EXPECT_EQ(t->find(v, {}, TrackerState{}, res, st), TrackError::bad_format);
  v.format = PixelFormat::bgr24;
  EXPECT_EQ(t->find(v, {}, TrackerState{}, res, st), TrackError::bad_format);
  v = img.view();
  v.data = nullptr;
  EXPECT_EQ(t->find(v, {}, TrackerState{}, res, st), TrackError::bad_frame);
  v = img.view();
  v.stride = 100;
  EXPECT_NE(t->find(v, {}, TrackerState{}, res, st), TrackError::ok);
  // A heap buffer of exactly the image: ASan would flag any read past it.
  std::vector<std::uint8_t> exact(img.bytes);
  v = ImageView{exact.data(), exact.size(), 320, 240, 640, PixelFormat::yuyv};
  EXPECT_EQ(t->find(v, {}, TrackerState{}, res, st), TrackError::ok);
  EXPECT_FALSE(res.found);
}

TEST(RegionTracker, TrackDoesNotAllocate) {
  TrackerSetup s{320, 240, &default_table(), nullptr};
  std::vector<std::unique_ptr<Tracker>> ts;
  for (auto k : tracker_kinds()) {
    auto r = make_tracker(k, s);
    ASSERT_TRUE(r) << r.error().message;
    ts.push_back(std::move(*r));
  }
  Scene empty = filled(320, 240, kField);
  Scene busy = filled(320, 240, kField);
  disc(busy, 100, 100, 8, kBall);
  rect(busy, 150, 20, 250, 60, kBlue);
  rect(busy, 10, 150, 40, 200, kBlack);
  segment(busy, 0, 180, 319, 170, 2, kLine);
  const Image e_img = empty.yuyv(), b_img = busy.yuyv();
  auto out = std::make_unique<TrackOutput>();
  const auto before = reflex::test::allocations();
  for (int i = 0; i < 5; ++i)
    for (auto& t : ts) {
      ASSERT_EQ(t->track((i % 2 ? b_img : e_img).view(), FrameInfo{std::uint64_t(i), {}}, out->state, *out), TrackError::ok);
    }
  EXPECT_EQ(reflex::test::allocations() - before, 0);
}

TEST(RegionTracker, CreateRejectsBadParameters) {
  RegionParams p;
  p.candidate_step = 0;
  EXPECT_FALSE(RegionTracker::create(p, 320, 240, default_table(), nullptr));
  EXPECT_FALSE(RegionTracker::create(RegionParams{}, 321, 240, default_table(), nullptr));
  EXPECT_FALSE(RegionTracker::create(RegionParams{}, 0, 240, default_table(), nullptr));
  p = RegionParams{};
  p.faint_share = 1.f;
  EXPECT_FALSE(RegionTracker::create(p, 320, 240, default_table(), nullptr));
}

namespace {

// A blue goal in front of a grey wall with sensor noise of `sigma` (chroma 0.75 of it).
Scene noisy_goal_scene(double sigma, unsigned seed, bool goal_line) {
  Scene im = filled(320, 240, kField);
  rect(im, 0, 0, 319, 40, kGrey);
  rect(im, 100, 30, 220, 80, kBlue);
  if (goal_line) rect(im, 0, 81, 319, 82, kLine);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, sigma);
  auto c8 = [](double v) { return static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0)); };
  for (auto& p : im.px) p = Yuv{c8(p.y + n(rng)), c8(p.u + 0.75 * n(rng)), c8(p.v + 0.75 * n(rng))};
  return im;
}

// A region tracker's result on `im` with parameters `p` (and a calibration of its own).
ObjectResult find_region(Scene& im, const RegionParams& p, const ColourTable& table = default_table()) {
  auto t = RegionTracker::create(p, 320, 240, table, nullptr);
  EXPECT_TRUE(t);
  ObjectResult r;
  TrackerState s;
  if (t) {
    EXPECT_EQ((*t)->find(im.view(), {}, TrackerState{}, r, s), TrackError::ok);
  }
  return r;
}

}  // namespace

// In a noisy frame the goal is grown on 2x2 block means (blocks_sigma): sensor noise that
// scatters single pixels out of the goal's colour and the carpet's does not break it up.
TEST(RegionTracker, NoisyFrameGoalIsGrownOnBlockMeans) {
  Scene im = noisy_goal_scene(40, 5, false);
  RegionParams p;
  ASSERT_TRUE(region_params_for("blue_goal", p));
  ASSERT_GT(p.blocks_sigma, 0.f);
  const ObjectResult a = find_region(im, p);
  p.blocks_sigma = p.coarse_sigma = 0;
  const ObjectResult b = find_region(im, p);
  ASSERT_TRUE(a.found);
  EXPECT_NEAR(a.bx, 100, 3);
  EXPECT_NEAR(a.bw, 121, 6);
  EXPECT_FALSE(b.found && std::abs(b.bw - 121) <= 6) << "without block means the noise breaks the goal up";
}

// Noise at which 2x2 means still scatter out of the goal's box (coarse_sigma: 4x4 means); the
// goal stands on a white line (a goal line), which 4x4 means blend with the carpet.
TEST(RegionTracker, VeryNoisyFrameGoalIsGrownOnFourByFourBlocks) {
  Scene im = noisy_goal_scene(80, 7, true);
  RegionParams p;
  ASSERT_TRUE(region_params_for("blue_goal", p));
  ASSERT_GT(p.coarse_sigma, p.blocks_sigma);
  const ObjectResult a = find_region(im, p);
  p.coarse_sigma = 0;
  const ObjectResult b = find_region(im, p);
  ASSERT_TRUE(a.found);
  EXPECT_NEAR(a.bx, 100, 4);
  EXPECT_NEAR(a.bw, 121, 8);
  EXPECT_NEAR(a.by + a.bh - 1, 80, 4);
  EXPECT_FALSE(b.found && std::abs(b.bw - 121) <= 8) << "2x2 means alone do not hold the goal together";
}

// A far post under a turn's motion blur is a blend with the wall behind it: the post's hue at
// less than half its chroma, out of a box fitted on the goal's face. The post tracker counts
// those faint colours as the post (faint_share); the goal's box alone does not find it.
TEST(RegionTracker, BlurredThinPostIsFoundInItsFaintColours) {
  const auto cfg = parse_colour_config(
      "version: 1\nclasses:\n"
      "  field:  { y: [30, 170], m: [14, 110], p: [205, 275] }\n"
      "  ball:   { y: [30, 230], m: [28, 182], p: [110, 148] }\n"
      "  yellow: { y: [150, 255], m: [60, 182], p: [152, 185] }\n",
      "post-test");
  ASSERT_TRUE(cfg) << cfg.error().message;
  const ColourTable table = compile(*cfg);
  auto mix = [](Yuv a, Yuv b, double s) {
    auto c = [s](std::uint8_t p, std::uint8_t q) { return static_cast<std::uint8_t>(std::lround(s * p + (1 - s) * q)); };
    return Yuv{c(a.y, b.y), c(a.u, b.u), c(a.v, b.v)};
  };
  Scene im = filled(320, 240, kField);
  rect(im, 0, 0, 319, 40, kGrey);
  rect(im, 200, 10, 203, 60, mix(kYellow, kGrey, 0.45));  // M ~41: faint for a box from M 60
  RegionParams p;
  ASSERT_TRUE(region_params_for("yellow_post", p));
  ASSERT_GT(p.faint_share, 0.f);
  const ObjectResult a = find_region(im, p, table);
  ASSERT_TRUE(a.found);
  EXPECT_NEAR(a.u, 201.5, 1.0);
  EXPECT_NEAR(a.bh, 51, 2);
  p.faint_share = 0;
  EXPECT_FALSE(find_region(im, p, table).found) << "the faint colours are what finds it";
  // The grey wall itself (no hue) never counts, whatever the share.
  p.faint_share = 0.9f;
  Scene wall = filled(320, 240, kField);
  rect(wall, 0, 0, 319, 40, kGrey);
  rect(wall, 200, 10, 203, 60, mix(kYellow, kGrey, 0.2));  // M ~18: the hue of noise
  EXPECT_FALSE(find_region(wall, p, table).found);
}
