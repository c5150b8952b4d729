// The hardware parts wired into the pipeline, through the fakes: a hard task's activity pin and
// the obstacle alarm (FakeGpio) as the executive's camera task drives them, without allocating;
// the robot config's `gpio:` and `cameras.*.controls`; the capture loop's pacing (a V4L2 camera
// over FakeV4l2 is never paced by the timer) and the camera state that reaches VISION_HEALTH.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "linux_side/capture/v4l2_fake.hpp"
#include "linux_side/hw/gpio_fake.hpp"
#include "linux_side/pipeline/capture_loop.hpp"
#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/sources.hpp"
#include "rt/tasks/hard_gpio.hpp"
#include "rt/tasks/task_runner.hpp"
#include "tests/support/alloc_counter.hpp"

REFLEX_TEST_COUNT_ALLOCATIONS();  // the no-allocation proof below

using namespace reflex;
using namespace reflex::pipeline;
using namespace reflex::tasks;
using namespace std::chrono_literals;

namespace {

constexpr unsigned kAlarmLine = 17, kPinFr = 5, kPinOm = 6;

hw::GpioConfig gpio_config() {
  hw::GpioConfig g;
  g.obstacle_alarm = hw::GpioConfig::Alarm{{"gpiochip0", kAlarmLine, false}, 0.5f, 0.55f};
  g.activity["Avoid_Fr"] = {"gpiochip0", kPinFr, false};
  g.activity["Avoid_Om"] = {"gpiochip0", kPinOm, false};
  return g;
}

vision::ObstacleScanResult scan_with(float nearest_m, bool metric = true) {
  vision::ObstacleScanResult s;
  s.metric = metric;
  s.n_sectors = 4;
  for (int i = 0; i < 4; ++i) {
    s.sectors[static_cast<std::size_t>(i)].found = true;
    s.sectors[static_cast<std::size_t>(i)].distance_m = nearest_m + static_cast<float>(i);
  }
  return s;
}

// Writes to `line` after index `from` of the fake's log, as (line, value) in global order.
std::vector<std::pair<unsigned, bool>> writes_since(const hw::FakeGpio& g, std::size_t from) {
  std::vector<std::pair<unsigned, bool>> out;
  for (std::size_t i = from; i < g.writes(); ++i) out.emplace_back(g.write(i).line, g.write(i).value);
  return out;
}

}  // namespace

TEST(HardTaskGpio, AlarmRaisedInTheActivationThatSawTheObstacleAndPinsToggleInOrder) {
  auto fake = std::make_shared<hw::FakeGpio>();
  auto set = hw::GpioSet::open(gpio_config(), fake);
  ASSERT_TRUE(set) << set.error().message;
  const HardTaskGpio fr{set->pin("Avoid_Fr"), set->alarm.get(), 0};
  ASSERT_NE(fr.pin, nullptr);
  ASSERT_NE(fr.alarm, nullptr);

  // Activation 1: an obstacle at 0.3 m (threshold 0.5 m).
  auto scan = scan_with(0.3f);
  bool pin_high_during_run = false, alarm_low_during_run = false;
  std::size_t from = fake->writes();
  auto r = run_hard_task(
      fr,
      [&]() noexcept {
        pin_high_during_run = fake->level(0, kPinFr);
        alarm_low_during_run = !fake->level(0, kAlarmLine);
        RunResult res;
        res.ok = res.found = true;
        return res;
      },
      [&]() noexcept -> const vision::ObstacleScanResult& { return scan; });
  EXPECT_TRUE(r.found);
  EXPECT_TRUE(pin_high_during_run);
  EXPECT_TRUE(alarm_low_during_run);
  EXPECT_TRUE(fake->level(0, kAlarmLine)) << "the alarm must be up when the activation that saw the obstacle ends";
  EXPECT_FALSE(fake->level(0, kPinFr));
  using W = std::vector<std::pair<unsigned, bool>>;
  EXPECT_EQ(writes_since(*fake, from), (W{{kPinFr, true}, {kAlarmLine, true}, {kPinFr, false}}));

  // Activation 2: nothing near any more (beyond release_m): lowered in that activation.
  scan = scan_with(2.0f);
  from = fake->writes();
  (void)run_hard_task(fr, [&]() noexcept { return RunResult{}; },
                      [&]() noexcept -> const vision::ObstacleScanResult& { return scan; });
  EXPECT_FALSE(fake->level(0, kAlarmLine));
  EXPECT_EQ(writes_since(*fake, from), (W{{kPinFr, true}, {kAlarmLine, false}, {kPinFr, false}}));

  // A scan without geometry (pixel radii) never raises the alarm.
  scan = scan_with(0.1f, false);
  (void)run_hard_task(fr, [&]() noexcept { return RunResult{}; },
                      [&]() noexcept -> const vision::ObstacleScanResult& { return scan; });
  EXPECT_FALSE(fake->level(0, kAlarmLine));
}

TEST(HardTaskGpio, NoGpioConfiguredDrivesNothing) {
  auto scan = scan_with(0.1f);
  int runs = 0;
  (void)run_hard_task(HardTaskGpio{}, [&]() noexcept { ++runs; return RunResult{}; },
                      [&]() noexcept -> const vision::ObstacleScanResult& { return scan; });
  EXPECT_EQ(runs, 1);
}

TEST(HardTaskGpio, AnActivationAllocatesNothing) {
  auto fake = std::make_shared<hw::FakeGpio>();
  auto set = hw::GpioSet::open(gpio_config(), fake);
  ASSERT_TRUE(set) << set.error().message;
  const HardTaskGpio om{set->pin("Avoid_Om"), set->alarm.get(), 1};
  auto near = scan_with(0.2f), far = scan_with(3.0f);
  const auto before = reflex::test::allocations();
  for (int i = 0; i < 100; ++i) {
    const auto& s = i % 2 ? near : far;  // toggles the alarm every activation
    (void)run_hard_task(om, [&]() noexcept { return RunResult{}; },
                        [&]() noexcept -> const vision::ObstacleScanResult& { return s; });
  }
  const auto after = reflex::test::allocations();
  EXPECT_EQ(after - before, 0u);
  std::vector<int> v(4);  // the counter moves for an allocation (so 0 above means something)
  EXPECT_GT(reflex::test::allocations(), after);
  EXPECT_EQ(set->alarm->raises(), 50u);
}

TEST(HardTaskGpio, NearestObstacleIgnoresEmptySectors) {
  vision::ObstacleScanResult s;
  s.metric = true;
  s.n_sectors = 3;
  s.sectors[0] = {true, {}, 0, 0, 0, 0, 1.5f, 0};
  s.sectors[1] = {false, {}, 0, 0, 0, 0, 0.1f, 0};  // not found: its distance is no obstacle
  s.sectors[2] = {true, {}, 0, 0, 0, 0, 0.8f, 0};
  EXPECT_FLOAT_EQ(nearest_obstacle_m(s), 0.8f);
  s.n_sectors = 0;
  EXPECT_EQ(nearest_obstacle_m(s), std::numeric_limits<float>::infinity());
}

TEST(HardTaskGpio, BusyLineIsAStartUpErrorNamingIt) {
  auto fake = std::make_shared<hw::FakeGpio>();
  fake->occupy(0, kAlarmLine, "motor-driver");
  auto set = hw::GpioSet::open(gpio_config(), fake);
  ASSERT_FALSE(set);
  EXPECT_NE(set.error().message.find("obstacle_alarm"), std::string::npos) << set.error().message;
  EXPECT_NE(set.error().message.find("motor-driver"), std::string::npos) << set.error().message;
}

// --- robot config: gpio: and cameras.*.controls ---

namespace {
const char* kRobot = R"(instance: t
cameras:
  front:
    source: v4l2
    path: /dev/video9
    controls: {exposure: 300, gain: 12, white_balance: 4500, brightness: 128}
  omni: {fps: 20}
processes:
  - {name: Avoid_Fr, camera: front, tracker: obstacles_front, period_ms: 50, priority: 45, class: hard}
  - {name: Ball_Om, camera: omni, tracker: ball_omni, period_ms: 50, priority: 40}
gpio:
  chip: gpiochip0
  obstacle_alarm: {line: 17, distance_m: 0.4, release_m: 0.45}
  activity:
    Avoid_Fr: {line: 5}
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}
std::string error_of(const std::string& text) {
  auto r = parse_config(text, "robot.yaml");
  return r ? "" : r.error().message;
}
}  // namespace

TEST(RobotConfigHw, GpioSectionAndCameraControlsParse) {
  auto cfg = parse_config(kRobot, "robot.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  ASSERT_TRUE(cfg->gpio.obstacle_alarm.has_value());
  EXPECT_EQ(cfg->gpio.obstacle_alarm->line.line, 17u);
  EXPECT_FLOAT_EQ(cfg->gpio.obstacle_alarm->distance_m, 0.4f);
  ASSERT_EQ(cfg->gpio.activity.count("Avoid_Fr"), 1u);
  EXPECT_EQ(cfg->gpio.activity.at("Avoid_Fr").line, 5u);

  // The controls reach what V4l2Source is asked for, in file order.
  const auto v = v4l2_config(cfg->cameras[0]);
  EXPECT_EQ(v.device, "/dev/video9");
  ASSERT_EQ(v.controls.size(), 4u);
  EXPECT_EQ(v.controls[0].name, "exposure");
  EXPECT_EQ(v.controls[0].value, 300);
  EXPECT_EQ(v.controls[2].name, "white_balance");
  EXPECT_EQ(v.controls[2].value, 4500);
  EXPECT_TRUE(cfg->cameras[1].controls.empty());
}

TEST(RobotConfigHw, NoGpioSectionMeansNoGpio) {
  const std::string text = kRobot;
  auto cfg = parse_config(text.substr(0, text.find("gpio:")), "robot.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_TRUE(cfg->gpio.empty());
}

TEST(RobotConfigHw, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(error_of(replace(kRobot, "gain: 12", "gian: 12")).rfind("robot.yaml:6: cameras.front.controls.gian: unknown camera control", 0), 0u)
      << error_of(replace(kRobot, "gain: 12", "gian: 12"));
  EXPECT_EQ(error_of(replace(kRobot, "gain: 12", "gain: high")).rfind("robot.yaml:6: cameras.front.controls.gain: 'high' is not an integer", 0), 0u)
      << error_of(replace(kRobot, "gain: 12", "gain: high"));
  EXPECT_NE(error_of(replace(kRobot, "controls: {exposure: 300, gain: 12, white_balance: 4500, brightness: 128}", "controls: [300, 12]")).find("cameras.front.controls"), std::string::npos);
  // gpio: errors come from the hw parser with file:line: key.
  const auto e = error_of(replace(kRobot, "{line: 17,", "{lin: 17,"));
  EXPECT_NE(e.find("robot.yaml:13"), std::string::npos) << e;
  EXPECT_NE(e.find("gpio.obstacle_alarm"), std::string::npos) << e;
  // An activity pin for a task that is not a hard task of the table.
  const auto a = error_of(replace(kRobot, "Avoid_Fr: {line: 5}", "Ball_Om: {line: 5}"));
  EXPECT_NE(a.find("gpio.activity.Ball_Om"), std::string::npos) << a;
}

// --- the capture loop: pacing and camera state ---

namespace {

class PacedStub final : public capture::FrameSource {
 public:
  capture::FrameFormat format() const override { return {}; }
  Result<void> start() override { return {}; }
  Result<capture::FrameMeta> next(std::span<std::uint8_t>, Duration) override { return capture::FrameMeta{}; }
  void stop() override {}
  bool self_paced() const override { return false; }
  std::string describe() const override { return "stub"; }
};

capture::V4l2Config cam_config() {
  capture::V4l2Config c;
  c.device = "/dev/video0";
  c.format.width = 320;
  c.format.height = 240;
  c.format.fps = 20;
  c.reconnect_backoff = 0ms;
  c.reconnect_backoff_max = 0ms;
  return c;
}

}  // namespace

TEST(CaptureLoop, CameraIsNotPacedByTheTimerButPacedSourcesAre) {
  auto dev = std::make_shared<capture::FakeV4l2>();
  auto src = capture::V4l2Source::open(cam_config(), dev);
  ASSERT_TRUE(src) << src.error().message;
  ASSERT_TRUE((*src)->start());
  dev->push(capture::FakeV4l2::Event::frame, 5);
  std::vector<std::uint8_t> buf(320 * 240 * 2);
  // A period of an hour: a timer in front of the camera would block the second frame for an hour.
  CapturePacer pacer(**src, Clock::now(), std::chrono::hours(1));
  EXPECT_TRUE(pacer.self_paced());
  for (int i = 0; i < 5; ++i) {
    pacer.wait();
    auto m = (*src)->next(buf, pacer.next_timeout());
    ASSERT_TRUE(m) << m.error().message;
    EXPECT_EQ(m->sequence, static_cast<std::uint64_t>(i));
  }
  EXPECT_EQ(pacer.timer_waits(), 0u);
  EXPECT_EQ(pacer.next_timeout(), 2 * std::chrono::hours(1));

  // A synthetic/recorded source is released by the timer, once per frame.
  PacedStub stub;
  CapturePacer paced(stub, Clock::now(), 1ms);
  for (int i = 0; i < 5; ++i) paced.wait();
  EXPECT_FALSE(paced.self_paced());
  EXPECT_EQ(paced.timer_waits(), 5u);
}

TEST(CaptureLoop, CameraStateAndLossesReachTheHealthEntry) {
  auto dev = std::make_shared<capture::FakeV4l2>();
  auto src = capture::V4l2Source::open(cam_config(), dev);
  ASSERT_TRUE(src) << src.error().message;
  CameraBlock cb{};
  publish_source_state(**src, cb);
  EXPECT_EQ(cb.state.load(), static_cast<std::uint32_t>(REFLEX_CAMSTATE_OFF));  // opened, not streaming
  ASSERT_TRUE((*src)->start());
  std::vector<std::uint8_t> buf(320 * 240 * 2);
  dev->push(capture::FakeV4l2::Event::frame);
  ASSERT_TRUE((*src)->next(buf, 50ms));
  dev->skip_sequence(3);
  dev->push(capture::FakeV4l2::Event::frame);
  ASSERT_TRUE((*src)->next(buf, 50ms));
  publish_source_state(**src, cb);
  cb.frames.store(2);
  ReflexCameraHealth h{};
  fill_camera_health(cb, "front", true, h);
  EXPECT_STREQ(h.name, "front");
  EXPECT_EQ(h.state, static_cast<std::uint32_t>(REFLEX_CAMSTATE_STREAMING));
  EXPECT_EQ(h.frames, 2u);
  EXPECT_EQ(h.dropped, 3u);
  EXPECT_EQ(h.lost, 0u);

  // Unplugged mid-stream: the health entry says lost (and counts it) while it reopens.
  dev->push(capture::FakeV4l2::Event::unplug);
  EXPECT_FALSE((*src)->next(buf, 50ms));
  publish_source_state(**src, cb);
  fill_camera_health(cb, "front", true, h);
  EXPECT_EQ(h.state, static_cast<std::uint32_t>(REFLEX_CAMSTATE_LOST));
  EXPECT_EQ(h.lost, 1u);
  // Its capture process gone (failed at start-up or died): OFF, whatever its last state was.
  fill_camera_health(cb, "front", false, h);
  EXPECT_EQ(h.state, static_cast<std::uint32_t>(REFLEX_CAMSTATE_OFF));
  cb.finished.store(1);
  fill_camera_health(cb, "front", false, h);
  EXPECT_EQ(h.state, static_cast<std::uint32_t>(REFLEX_CAMSTATE_ENDED));
}

// --- the GPIO frame trigger as a camera's frame source (`pacing: trigger`), through the fake ---

TEST(CaptureLoop, ATriggeredCameraTakesAFrameAtEachEdgeStampedWithTheEdge) {
  auto gpio = std::make_shared<hw::FakeGpio>();
  hw::GpioConfig::Trigger t{{"gpiochip0", 22, false}, hw::Edge::rising};
  auto trig = hw::FrameTrigger::create(gpio, t, "omni");
  ASSERT_TRUE(trig) << trig.error().message;
  PacedStub stub;
  // A 1 ms timer would release five frames in 5 ms; the trigger releases exactly one per edge.
  CapturePacer pacer(stub, Clock::now(), 1ms, trig->get());
  ASSERT_TRUE(pacer.triggered());
  EXPECT_FALSE(pacer.wait()) << "no edge: no frame (after two periods)";
  EXPECT_EQ(pacer.trigger_timeouts(), 1u);
  const auto e1 = monotonic_now() - 3ms;  // the edge's kernel timestamp, before the wait returns
  gpio->inject_edge(0, 22, e1);
  ASSERT_TRUE(pacer.wait());
  EXPECT_EQ(pacer.last_release(), e1) << "the frame is stamped with its edge, not with the wake-up";
  EXPECT_EQ(pacer.missed_edges(), 0u);
  // Three edges while the loop was busy: one frame, two edges counted as frames not taken.
  const auto e4 = monotonic_now();
  for (int i = 0; i < 3; ++i) gpio->inject_edge(0, 22, e4 - std::chrono::milliseconds(2 - i));
  ASSERT_TRUE(pacer.wait());
  EXPECT_EQ(pacer.missed_edges(), 2u);
  EXPECT_EQ(pacer.last_release(), e4) << "the newest edge";
  EXPECT_EQ(pacer.timer_waits(), 0u) << "the frame-rate timer is not used";
}

TEST(RobotConfigHw, TriggerPacingNeedsItsLineAndAPacedSource) {
  const std::string with_line = replace(kRobot, "  activity:\n", "  frame_trigger:\n    omni: {line: 22}\n  activity:\n");
  auto cfg = parse_config(replace(with_line, "omni: {fps: 20}", "omni: {fps: 20, pacing: trigger}"), "robot.yaml");
  ASSERT_TRUE(cfg) << cfg.error().message;
  EXPECT_TRUE(cfg->cameras[1].trigger_paced);
  EXPECT_FALSE(cfg->cameras[0].trigger_paced);
  // pacing: trigger without a line.
  auto e = error_of(replace(kRobot, "omni: {fps: 20}", "omni: {fps: 20, pacing: trigger}"));
  EXPECT_EQ(e.rfind("robot.yaml:7: cameras.omni.pacing: trigger needs a line: gpio.frame_trigger.omni", 0), 0u) << e;
  // A line without pacing: trigger (its frames would silently come from the timer).
  e = error_of(with_line);
  EXPECT_NE(e.find("cameras.omni.pacing"), std::string::npos) << e;
  // A V4L2 camera paces itself.
  e = error_of(replace(replace(kRobot, "  activity:\n", "  frame_trigger:\n    front: {line: 22}\n  activity:\n"),
                       "    path: /dev/video9\n", "    path: /dev/video9\n    pacing: trigger\n"));
  EXPECT_NE(e.find("cameras.front.pacing: trigger paces sources"), std::string::npos) << e;
  e = error_of(replace(kRobot, "omni: {fps: 20}", "omni: {fps: 20, pacing: strobe}"));
  EXPECT_NE(e.find("cameras.omni.pacing"), std::string::npos) << e;
}
