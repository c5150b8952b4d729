// V4l2Source against the driver-like fake: negotiation (granted != asked), buffers, sequence gaps,
// EAGAIN, timeouts, corrupt buffers, ENODEV mid-stream with reconnect, controls, start-up errors.
#include <linux/videodev2.h>

#include <gtest/gtest.h>

#include <thread>

#include "linux_side/capture/v4l2_fake.hpp"
#include "linux_side/capture/v4l2_source.hpp"

using namespace reflex;
using namespace reflex::capture;
using namespace std::chrono_literals;
using Ev = FakeV4l2::Event;

namespace {

V4l2Config config(int w = 320, int h = 240, double fps = 20) {
  V4l2Config c;
  c.device = "/dev/video0";
  c.format.width = w;
  c.format.height = h;
  c.format.fps = fps;
  c.buffers = 4;
  c.reconnect_backoff = 0ms;  // tests: reopen on the next call (the doubling is checked separately)
  c.reconnect_backoff_max = 0ms;
  return c;
}

struct Rig {
  std::shared_ptr<FakeV4l2> dev = std::make_shared<FakeV4l2>();
  std::vector<std::uint8_t> frame = std::vector<std::uint8_t>(640 * 480 * 2);
  std::unique_ptr<V4l2Source> src;
  void open(V4l2Config c = config()) {
    auto s = V4l2Source::open(std::move(c), dev);
    ASSERT_TRUE(s) << s.error().message;
    src = std::move(*s);
  }
  Result<FrameMeta> next() { return src->next(frame, 50ms); }
};

}  // namespace

TEST(V4l2Source, NegotiatesYuyvAndStreamsFramesInOrder) {
  Rig r;
  r.open();
  EXPECT_EQ(r.src->format().width, 320);
  EXPECT_EQ(r.src->format().height, 240);
  EXPECT_DOUBLE_EQ(r.src->format().fps, 20.0);
  EXPECT_EQ(r.src->buffer_count(), 4u);
  EXPECT_EQ(r.dev->mapped, 4);
  EXPECT_TRUE(r.src->self_paced());
  EXPECT_EQ(r.src->state(), CameraState::closed);
  ASSERT_TRUE(r.src->start());
  EXPECT_EQ(r.src->state(), CameraState::streaming);
  r.dev->push(Ev::frame, 10);
  for (std::uint64_t i = 0; i < 10; ++i) {
    auto m = r.next();
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->sequence, i);
    EXPECT_EQ(m->dropped_before, 0u);
    EXPECT_EQ(m->bytes_used, 320u * 240 * 2);
    EXPECT_EQ(r.frame[0], static_cast<std::uint8_t>(i));  // the bytes of that buffer were copied
    EXPECT_LE(m->capture_time, monotonic_now());
  }
  EXPECT_EQ(r.src->counters().frames, 10u);
  EXPECT_NE(r.src->describe().find("fakecam"), std::string::npos);
  r.src->stop();
  EXPECT_EQ(r.dev->stream_offs, 1);
  r.src.reset();
  EXPECT_EQ(r.dev->mapped, 0);
  EXPECT_EQ(r.dev->open_fds, 0);
}

TEST(V4l2Source, ReportsTheFormatTheDriverGrantedNotTheOneAsked) {
  Rig r;
  r.dev->max_fps = 15;
  r.dev->max_buffers = 3;
  r.open(config(400, 300, 25));
  EXPECT_EQ(r.dev->asked_width, 400u);
  EXPECT_EQ(r.src->requested().width, 400);
  EXPECT_EQ(r.src->format().width, 320);   // nearest size the driver has
  EXPECT_EQ(r.src->format().height, 240);
  EXPECT_DOUBLE_EQ(r.src->format().fps, 15.0);
  EXPECT_EQ(r.src->buffer_count(), 3u);
  EXPECT_EQ(r.src->format().bytes(), 320u * 240 * 2);
}

TEST(V4l2Source, NoRateControlKeepsTheAskedRate) {
  Rig r;
  r.dev->has_rate_control = false;
  r.open(config(640, 480, 10));
  EXPECT_EQ(r.src->format().width, 640);
  EXPECT_DOUBLE_EQ(r.src->format().fps, 10.0);
}

TEST(V4l2Source, SequenceGapsAreCountedAsDrops) {
  Rig r;
  r.open();
  ASSERT_TRUE(r.src->start());
  r.dev->push(Ev::frame, 2);
  ASSERT_TRUE(r.next());
  ASSERT_TRUE(r.next());
  r.dev->skip_sequence(3);
  r.dev->push(Ev::frame);
  auto m = r.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 5u);
  EXPECT_EQ(m->dropped_before, 3u);
  r.dev->push(Ev::frame);
  m = r.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->dropped_before, 0u);
  EXPECT_EQ(r.src->counters().dropped, 3u);
}

TEST(V4l2Source, EagainIsASpuriousWakeUpNotAnError) {
  Rig r;
  r.open();
  ASSERT_TRUE(r.src->start());
  r.dev->push(Ev::eagain, 2);
  r.dev->push(Ev::frame);
  auto m = r.next();
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->sequence, 0u);
  EXPECT_EQ(r.src->counters().eagain, 2u);
  EXPECT_EQ(r.src->counters().timeouts, 0u);
}

TEST(V4l2Source, TimeoutIsReportedAsTimedOut) {
  Rig r;
  r.open();
  ASSERT_TRUE(r.src->start());
  r.dev->push(Ev::timeout);
  auto m = r.next();
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, Errc::timed_out);
  EXPECT_EQ(r.src->state(), CameraState::streaming);
  EXPECT_EQ(r.src->counters().timeouts, 1u);
}

TEST(V4l2Source, CorruptBufferIsDroppedAndTheNextFrameDelivered) {
  Rig r;
  r.open();
  ASSERT_TRUE(r.src->start());
  r.dev->push(Ev::corrupt);
  r.dev->push(Ev::frame);
  auto m = r.next();
  ASSERT_TRUE(m);
  EXPECT_EQ(m->sequence, 1u);
  EXPECT_EQ(r.src->counters().dropped, 1u);
  EXPECT_EQ(r.src->counters().frames, 1u);
}

TEST(V4l2Source, UnpluggedMidStreamIsReportedAndReopenedWhenBack) {
  Rig r;
  r.open();
  ASSERT_TRUE(r.src->start());
  r.dev->push(Ev::frame, 2);
  r.dev->push(Ev::unplug);
  ASSERT_TRUE(r.next());
  ASSERT_TRUE(r.next());
  auto m = r.next();
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, Errc::io);
  EXPECT_NE(m.error().message.find("unplugged"), std::string::npos) << m.error().message;
  EXPECT_EQ(r.src->state(), CameraState::lost);
  EXPECT_EQ(r.dev->mapped, 0);     // buffers released with the dead fd
  EXPECT_EQ(r.dev->open_fds, 0);

  // Still gone: each call tries once and fails without blocking; the system keeps calling.
  m = r.next();
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("reopen failed"), std::string::npos) << m.error().message;
  EXPECT_EQ(r.src->state(), CameraState::lost);

  r.dev->replug();
  m = r.next();  // reopens, renegotiates, streams again; reports no frame this call
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, Errc::timed_out);
  EXPECT_EQ(r.src->state(), CameraState::streaming);
  EXPECT_EQ(r.dev->stream_ons, 2);
  EXPECT_EQ(r.dev->mapped, 4);
  r.dev->push(Ev::frame);
  m = r.next();
  ASSERT_TRUE(m) << m.error().message;
  EXPECT_EQ(m->dropped_before, 0u);  // a new stream: no gap against the old one's numbers
  const auto c = r.src->counters();
  EXPECT_EQ(c.disconnects, 1u);
  EXPECT_EQ(c.reconnects, 1u);
  EXPECT_EQ(c.frames, 3u);
}

TEST(V4l2Source, ReconnectBacksOffAndDoesNotHammerTheDevice) {
  Rig r;
  auto c = config();
  c.reconnect_backoff = 10s;  // nothing in this test waits that long
  c.reconnect_backoff_max = 60s;
  r.open(c);
  ASSERT_TRUE(r.src->start());
  r.dev->push(Ev::unplug);
  ASSERT_FALSE(r.next());
  const int opens = r.dev->opens;
  r.dev->replug();
  for (int i = 0; i < 5; ++i) {
    auto m = r.next();
    ASSERT_FALSE(m);
    EXPECT_NE(m.error().message.find("next reopen in"), std::string::npos) << m.error().message;
  }
  EXPECT_EQ(r.dev->opens, opens);  // within the back-off: no open() at all
  EXPECT_EQ(r.src->state(), CameraState::lost);
}

TEST(V4l2Source, ControlsAreSetReadBackAndUnknownOnesReported) {
  Rig r;
  auto c = config();
  c.controls = {{"brightness", 100}, {"white_balance", 4004}, {"exposure", 300}, {"gain", 500},
                {"saturation", 50}, {"zoom", 3}};
  r.open(c);
  const auto& rep = r.src->controls();
  ASSERT_EQ(rep.size(), 6u);
  EXPECT_TRUE(rep[0].applied);
  EXPECT_EQ(rep[0].readback, 100);
  EXPECT_TRUE(rep[0].problem.empty()) << rep[0].problem;
  EXPECT_EQ(r.dev->controls[V4L2_CID_BRIGHTNESS].value, 100);
  EXPECT_TRUE(rep[1].applied);  // rounded to the driver's step: reported
  EXPECT_EQ(rep[1].readback, 4000);
  EXPECT_NE(rep[1].problem.find("reads back 4000"), std::string::npos) << rep[1].problem;
  EXPECT_TRUE(rep[2].applied);
  EXPECT_EQ(rep[2].id, static_cast<std::uint32_t>(V4L2_CID_EXPOSURE_ABSOLUTE));
  EXPECT_FALSE(rep[3].applied);  // out of range
  EXPECT_NE(rep[3].problem.find("0..100"), std::string::npos) << rep[3].problem;
  EXPECT_FALSE(rep[4].applied);  // known to reflex, not offered by this camera
  EXPECT_NE(rep[4].problem.find("not offered"), std::string::npos) << rep[4].problem;
  EXPECT_EQ(rep[5].id, 0u);
  EXPECT_NE(rep[5].problem.find("unknown control 'zoom'"), std::string::npos) << rep[5].problem;
}

TEST(V4l2Source, StartUpErrorsNameTheDeviceAndTheFix) {
  {
    auto dev = std::make_shared<FakeV4l2>();
    auto c = config();
    c.device = "/dev/video7";
    auto s = V4l2Source::open(c, dev);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, Errc::not_found);
    EXPECT_NE(s.error().message.find("/dev/video7: no such camera"), std::string::npos) << s.error().message;
  }
  {
    auto dev = std::make_shared<FakeV4l2>();
    dev->busy = true;
    auto s = V4l2Source::open(config(), dev);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, Errc::busy);
    EXPECT_NE(s.error().message.find("busy"), std::string::npos) << s.error().message;
    EXPECT_EQ(dev->open_fds, 0);  // nothing leaked on the failure path
  }
  {
    auto dev = std::make_shared<FakeV4l2>();
    dev->pixel_formats = {V4L2_PIX_FMT_MJPEG};
    auto s = V4l2Source::open(config(), dev);
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, Errc::unsupported);
    EXPECT_NE(s.error().message.find("no YUYV; the driver offers MJPG"), std::string::npos) << s.error().message;
    EXPECT_EQ(dev->open_fds, 0);
  }
  {
    auto dev = std::make_shared<FakeV4l2>();
    dev->capture_capable = false;
    auto s = V4l2Source::open(config(), dev);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("not a video capture node"), std::string::npos) << s.error().message;
  }
  {
    auto c = config();
    c.buffers = 1;
    auto s = V4l2Source::open(c, std::make_shared<FakeV4l2>());
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().code, Errc::invalid_argument);
  }
}

TEST(V4l2Source, MissingRealDeviceGivesAClearError) {
  auto c = config();
  c.device = "/dev/reflex-no-such-video";
  auto s = V4l2Source::open(c);  // the real syscalls
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::not_found);
  EXPECT_NE(s.error().message.find("no such camera"), std::string::npos) << s.error().message;
}
