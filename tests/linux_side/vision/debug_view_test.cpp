// Debug view: annotated PNGs are written and read back with the expected size and content; bad
// frames are errors; no window without a display.
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/debug_view.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/region_tracker.hpp"
#include "paint.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

TEST(DebugView, WritesAnnotatedPng) {
  const ColourTable t = compile(default_colour_config());
  Scene sc(320, 240, kField);
  disc(sc, 100, 120, 8, kBall);
  rect(sc, 200, 60, 240, 100, kBlack);
  const Image im = sc.yuyv();
  RegionParams p;
  region_params_for("ball_front", p);
  auto tr = std::move(*RegionTracker::create(p, 320, 240, t, nullptr));
  ObjectResult ball;
  TrackerState st;
  ASSERT_EQ(tr->find(im.view(), {}, {}, ball, st), TrackError::ok);
  ASSERT_TRUE(ball.found);
  ScanParams sp;
  scan_params_for("obstacles_omni", sp);
  auto scan = std::move(*ObstacleScan::create(sp, 320, 240, t, nullptr));
  ObstacleScanResult obs;
  ObjectResult sum;
  ASSERT_EQ(scan->scan(im.view(), {}, obs, sum), TrackError::ok);
  const DebugObject objs[] = {{"ball", ball}};
  auto img = render_debug(im.view(), t, DebugScene{objs, scan.get(), &obs, nullptr, "test"});
  ASSERT_TRUE(img) << img.error().message;
  EXPECT_EQ(img->cols, 2 * 2 * 320);  // side by side, scaled 2x
  EXPECT_EQ(img->rows, 2 * 240);
  const std::string path = ::testing::TempDir() + "/vision_debug.png";
  ASSERT_TRUE(write_png(*img, path));
  const cv::Mat back = cv::imread(path);
  ASSERT_EQ(back.cols, img->cols);
  // The classified half paints the ball orange (BGR 0,128,255) at its centre.
  const cv::Vec3b c = back.at<cv::Vec3b>(2 * 121, 640 + 2 * 99);
  EXPECT_EQ(c, cv::Vec3b(0, 128, 255));
  EXPECT_FALSE(write_png(*img, "/nonexistent/dir/x.png"));
}

TEST(DebugView, BadFramesAreErrors) {
  const ColourTable t = compile(default_colour_config());
  Image im = Scene(320, 240, kField).yuyv();
  ImageView v = im.view();
  v.size_bytes = 10;
  EXPECT_FALSE(render_debug(v, t, {}));
  v = im.view();
  v.format = PixelFormat::bgr24;
  EXPECT_FALSE(classified_bgr(v, t));
}

TEST(DebugView, NoWindowWithoutDisplay) {
  ::unsetenv("DISPLAY");
  EXPECT_FALSE(DebugWindow::open_if_display("reflex").has_value());
}
