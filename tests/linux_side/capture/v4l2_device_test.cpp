// V4l2Source against a real camera: runs when a V4L2 capture node exists ($REFLEX_TEST_VIDEO or the
// first /dev/video* that opens as a capture device), skips with the reason otherwise.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "linux_side/capture/v4l2_source.hpp"

using namespace reflex;
using namespace reflex::capture;
using namespace std::chrono_literals;

TEST(V4l2Device, StreamsFramesFromARealCamera) {
  std::vector<std::string> candidates;
  if (const char* e = std::getenv("REFLEX_TEST_VIDEO")) candidates.emplace_back(e);
  std::error_code ec;
  for (const auto& d : std::filesystem::directory_iterator("/dev", ec))
    if (d.path().filename().string().rfind("video", 0) == 0) candidates.push_back(d.path().string());
  if (candidates.empty()) GTEST_SKIP() << "no /dev/video* on this machine (set REFLEX_TEST_VIDEO=/dev/videoN)";

  std::unique_ptr<V4l2Source> src;
  std::string why;
  for (const auto& path : candidates) {
    V4l2Config c;
    c.device = path;
    auto s = V4l2Source::open(c);
    if (s) {
      src = std::move(*s);
      break;
    }
    why += s.error().message + "; ";
  }
  if (!src) GTEST_SKIP() << "no usable YUYV capture device: " << why;
  ASSERT_TRUE(src->start());
  std::vector<std::uint8_t> buf(src->format().bytes());
  int got = 0;
  std::uint64_t last = 0;
  for (int i = 0; i < 40 && got < 10; ++i) {
    auto m = src->next(buf, 1s);
    if (!m) continue;
    if (got) {
      EXPECT_GT(m->sequence, last);
    }
    last = m->sequence;
    ++got;
  }
  EXPECT_EQ(got, 10) << src->describe();
  src->stop();
}
