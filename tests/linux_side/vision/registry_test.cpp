// Tracker registry: every kind creates, names round-trip, unknown kinds are errors.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "linux_side/vision/ball_detector.hpp"
#include "linux_side/vision/camera_vision.hpp"
#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/tracker_registry.hpp"

using namespace reflex::vision;

TEST(TrackerRegistry, EveryKindCreatesWithItsName) {
  const ColourTable t = compile(default_colour_config());
  for (auto k : tracker_kinds()) {
    for (auto [w, h] : {std::pair{320, 240}, std::pair{640, 480}}) {
      auto r = make_tracker(k, TrackerSetup{w, h, &t, nullptr});
      ASSERT_TRUE(r) << k << ": " << r.error().message;
      EXPECT_EQ((*r)->kind(), k);
      EXPECT_EQ((*r)->width(), w);
    }
  }
  EXPECT_EQ(tracker_kinds().size(), 10u);
}

TEST(TrackerRegistry, UnknownKindAndMissingTableAreErrors) {
  const ColourTable t = compile(default_colour_config());
  auto r = make_tracker("ball_rear", TrackerSetup{320, 240, &t, nullptr});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("unknown tracker kind 'ball_rear' (known: ball_front"), std::string::npos);
  EXPECT_FALSE(make_tracker("ball_front", TrackerSetup{320, 240, nullptr, nullptr}));
  EXPECT_FALSE(make_tracker("ball_front", TrackerSetup{321, 240, &t, nullptr}));
}

// A camera file's ball_search section reaches the ball detector; bad keys name file and key.
TEST(TrackerRegistry, BallSearchFromTheCameraFile) {
  const std::string dir = ::testing::TempDir() + "reflex_ball_search_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& body) {
    std::ofstream(dir + "/" + name) << "%YAML:1.0\n---\n" << body;
    return dir + "/" + name;
  };
  auto cv = load_camera_vision(
      write("good.yaml", "ball_search:\n   max_distance_m: 7.5\n   max_candidates: 12\n   blend_min_share: 0\n   enough_score: 0.8\n"), 320, 240);
  ASSERT_TRUE(cv) << cv.error().message;
  ASSERT_TRUE(cv->has_ball);
  EXPECT_FLOAT_EQ(cv->ball.max_distance_m, 7.5f);
  EXPECT_FLOAT_EQ(cv->ball.blend_min_share, 0.f);  // the ball-carpet mixes switched off
  EXPECT_EQ(cv->ball.max_candidates, 12);
  EXPECT_FLOAT_EQ(cv->ball.enough_score, 0.8f);
  EXPECT_FLOAT_EQ(cv->ball.min_score, BallParams{}.min_score);  // omitted: the default
  const ColourTable t = compile(default_colour_config());
  TrackerSetup s{320, 240, &t, nullptr};
  s.ball = &cv->ball;
  auto r = make_tracker("ball_front", s);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ((*r)->kind(), "ball_front");
  EXPECT_FLOAT_EQ(static_cast<const BallDetector&>(**r).params().max_distance_m, 7.5f);
  auto bad = load_camera_vision(write("bad.yaml", "ball_search:\n   max_distanse_m: 7.5\n"), 320, 240);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("bad.yaml: ball_search.max_distanse_m: unknown key"), std::string::npos) << bad.error().message;
  auto range = load_camera_vision(write("range.yaml", "ball_search:\n   min_score: 3\n"), 320, 240);
  ASSERT_FALSE(range);
  EXPECT_NE(range.error().message.find("ball_search.min_score"), std::string::npos) << range.error().message;
  auto margin = load_camera_vision(write("margin.yaml", "obstacle_scan:\n   free_margin: [ 20, 10 ]\n"), 320, 240);
  ASSERT_FALSE(margin);
  EXPECT_NE(margin.error().message.find("margin.yaml: obstacle_scan.free_margin: expected [y, m, p_deg]"), std::string::npos)
      << margin.error().message;
  auto good_margin = load_camera_vision(write("gm.yaml", "obstacle_scan:\n   free_margin: [ 20, 10, 15 ]\n   mask_margin: 0.01\n"), 320, 240);
  ASSERT_TRUE(good_margin) << good_margin.error().message;
  EXPECT_FLOAT_EQ(good_margin->scan.free_margin_m, 10.f);
  EXPECT_FLOAT_EQ(good_margin->scan.mask_margin, 0.01f);
  std::filesystem::remove_all(dir);
}
