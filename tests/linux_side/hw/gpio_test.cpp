// GPIO through the seam: config errors (file:line: key), chip lookup by name/label/path/number,
// missing chip and busy line at start-up, the obstacle alarm raised inside the activation that
// saw the obstacle, activity pins in order, hysteresis, the frame trigger as an EventSource,
// and no allocation on the hot calls (counting operator new).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "linux_side/hw/gpio.hpp"
#include "linux_side/hw/gpio_fake.hpp"
#include "tests/support/alloc_counter.hpp"

REFLEX_TEST_COUNT_ALLOCATIONS();

using namespace reflex;
using namespace reflex::hw;
using namespace std::chrono_literals;

namespace {

constexpr float kNone = std::numeric_limits<float>::infinity();

Result<GpioConfig> parse(const std::string& text) {
  auto doc = reflex::config::Document::parse(text, "robot.yaml");
  if (!doc) return reflex::Unexpected<reflex::Error>{doc.error()};
  return parse_gpio_config(doc->root()["gpio"]);
}

GpioConfig demo_config() {
  auto c = parse(R"(
gpio:
  chip: gpiochip0
  obstacle_alarm: {line: 17, distance_m: 0.5, release_m: 0.6}
  activity:
    Avoid_Fr: {line: 5}
    Avoid_Om: {line: 6}
  frame_trigger:
    front: {line: 22, edge: rising}
)");
  EXPECT_TRUE(c) << c.error().message;
  return *c;
}

}  // namespace

TEST(GpioConfig, ParsesEveryRoleWithTheDefaultChip) {
  const auto c = demo_config();
  ASSERT_TRUE(c.obstacle_alarm);
  EXPECT_EQ(c.obstacle_alarm->line.chip, "gpiochip0");
  EXPECT_EQ(c.obstacle_alarm->line.line, 17u);
  EXPECT_FLOAT_EQ(c.obstacle_alarm->distance_m, 0.5f);
  EXPECT_EQ(c.activity.size(), 2u);
  EXPECT_EQ(c.activity.at("Avoid_Om").line, 6u);
  EXPECT_EQ(c.frame_trigger.at("front").edge, Edge::rising);
  auto none = parse(R"(other: 1)");
  ASSERT_TRUE(none);
  EXPECT_TRUE(none->empty());
}

TEST(GpioConfig, ErrorsNameFileLineAndKey) {
  auto e = parse("gpio:\n  obstacle_alarm: {chip: gpiochip0}\n");
  ASSERT_FALSE(e);
  EXPECT_EQ(e.error().message.rfind("robot.yaml:2: gpio.obstacle_alarm.line: missing", 0), 0u) << e.error().message;
  e = parse("gpio:\n  activity:\n    Avoid_Fr: {line: 3}\n");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("gpio.activity.Avoid_Fr.chip: missing"), std::string::npos) << e.error().message;
  e = parse("gpio:\n  chip: c\n  frame_trigger:\n    front: {line: 3, edge: up}\n");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("robot.yaml:4: gpio.frame_trigger.front.edge: 'up'"), std::string::npos)
      << e.error().message;
  e = parse("gpio:\n  chip: c\n  alarm: {line: 3}\n");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("robot.yaml:3: gpio.alarm: unknown key"), std::string::npos) << e.error().message;
  e = parse("gpio:\n  chip: c\n  obstacle_alarm: {line: 3}\n  activity: {Avoid_Fr: {line: 3}}\n");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("already gpio.obstacle_alarm"), std::string::npos) << e.error().message;
  e = parse("gpio:\n  chip: c\n  obstacle_alarm: {line: 3, distance_m: -1}\n");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("distance_m: must be > 0"), std::string::npos) << e.error().message;
}

TEST(GpioStartUp, ChipIsFoundByNameLabelPathOrNumber) {
  auto gpio = std::make_shared<FakeGpio>(std::vector<FakeGpio::Chip>{{"gpiochip0", "pinctrl", 8}, {"gpiochip1", "robot-io", 8}});
  for (const char* spec : {"gpiochip1", "robot-io", "/dev/gpiochip1", "1"}) {
    auto p = ActivityPin::create(gpio, LineSpec{spec, 2, false}, "T");
    ASSERT_TRUE(p) << spec << ": " << p.error().message;
    ASSERT_EQ((*p)->begin(), GpioError::ok);
    EXPECT_TRUE(gpio->level(1, 2)) << spec;
    ASSERT_EQ((*p)->end(), GpioError::ok);
  }
}

TEST(GpioStartUp, MissingChipAndBusyLineAreClearErrors) {
  auto gpio = std::make_shared<FakeGpio>();
  auto cfg = demo_config();
  cfg.obstacle_alarm->line.chip = "gpiochip9";
  auto s = GpioSet::open(cfg, gpio);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::not_found);
  EXPECT_NE(s.error().message.find("gpio.obstacle_alarm: gpio chip 'gpiochip9' not found"), std::string::npos)
      << s.error().message;

  gpio->occupy(0, 5, "spi0 CS1");
  s = GpioSet::open(demo_config(), gpio);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::busy);
  EXPECT_NE(s.error().message.find("gpio.activity.Avoid_Fr: gpio gpiochip0 line 5 is busy (used by 'spi0 CS1')"),
            std::string::npos)
      << s.error().message;

  auto bad = demo_config();
  bad.activity["Avoid_Om"].line = 40;
  s = GpioSet::open(bad, std::make_shared<FakeGpio>());
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("has lines 0..31, not 40"), std::string::npos) << s.error().message;
}

TEST(GpioStartUp, RealLibgpiodReportsAMissingChip) {
  auto s = ActivityPin::create(make_libgpiod_backend(), LineSpec{"reflex-no-such-chip", 0, false}, "T");
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, Errc::not_found);
  EXPECT_NE(s.error().message.find("gpiodetect"), std::string::npos) << s.error().message;
}

// A hard obstacle task as the executive runs it: pin up, scan, report the nearest obstacle, pin down.
// The alarm write must fall between the pin's rising and falling writes of the same activation.
TEST(ObstacleAlarm, RaisedWithinTheActivationThatSawTheObstacle) {
  auto gpio = std::make_shared<FakeGpio>();
  auto set = GpioSet::open(demo_config(), gpio);
  ASSERT_TRUE(set) << set.error().message;
  ActivityPin* pin = set->pin("Avoid_Fr");
  ASSERT_NE(pin, nullptr);
  EXPECT_EQ(set->pin("Ball_Fr"), nullptr);
  const float nearest[] = {2.0f, 1.1f, 0.45f, 0.3f, 0.58f, 0.7f, kNone, 0.2f};
  const bool expect_raised[] = {false, false, true, true, true, false, false, true};  // 0.58 < release 0.6
  for (std::size_t i = 0; i < std::size(nearest); ++i) {
    ActivityPin::Scope scope(pin);
    auto r = set->alarm->report(0, nearest[i]);
    ASSERT_TRUE(r);
    EXPECT_EQ(*r, expect_raised[i]) << "activation " << i;
    EXPECT_EQ(gpio->level(0, 17), expect_raised[i]) << "activation " << i;  // on the wire before the body ends
  }
  // The log: per activation pin 5 up, [alarm 17 change], pin 5 down — in that order.
  std::vector<std::string> seq;
  for (std::size_t i = 0; i < gpio->writes(); ++i) {
    const auto& w = gpio->write(i);
    seq.push_back(std::to_string(w.line) + (w.value ? "+" : "-"));
  }
  const std::vector<std::string> want = {"5+", "5-", "5+", "5-", "5+", "17+", "5-", "5+", "5-", "5+", "5-",
                                         "5+", "17-", "5-", "5+", "5-", "5+", "17+", "5-"};
  EXPECT_EQ(seq, want);
  EXPECT_EQ(set->alarm->raises(), 2u);
}

TEST(ObstacleAlarm, AnyReporterNearKeepsItRaised) {
  auto gpio = std::make_shared<FakeGpio>();
  auto a = ObstacleAlarm::create(gpio, GpioConfig::Alarm{{"gpiochip0", 3, true}, 0.5f, 0.5f}, 2);
  ASSERT_TRUE(a);
  EXPECT_TRUE(gpio->level(0, 3));            // active-low: idle is physically high
  EXPECT_TRUE(*(*a)->report(0, 0.4f));       // front near
  EXPECT_FALSE(gpio->level(0, 3));           // asserted = physically low
  EXPECT_TRUE(*(*a)->report(1, 0.3f));       // omni near too
  EXPECT_TRUE(*(*a)->report(0, kNone));      // front clear, omni still near
  EXPECT_FALSE(*(*a)->report(1, 3.0f));      // both clear
  EXPECT_TRUE(gpio->level(0, 3));
  EXPECT_FALSE((*a)->report(5, 0.1f));       // no such reporter: refused, nothing written
  gpio->fail_sets = 1;
  auto r = (*a)->report(0, 0.1f);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(), GpioError::io);
}

TEST(FrameTrigger, EdgesAreFrameArrivalsForAnEventTask) {
  auto gpio = std::make_shared<FakeGpio>();
  auto set = GpioSet::open(demo_config(), gpio);
  ASSERT_TRUE(set) << set.error().message;
  auto& trig = *set->triggers.at("front");
  exec::EventSource& src = trig;
  EXPECT_EQ(src.current(), 0u);
  // Nothing pending: times out at the deadline.
  auto w = src.wait(0, monotonic_now() + 1ms);
  EXPECT_EQ(w.status, exec::WaitStatus::timed_out);
  const auto t1 = monotonic_now();
  gpio->inject_edge(0, 22, t1);
  w = src.wait(0, monotonic_now() + 10s);
  EXPECT_EQ(w.status, exec::WaitStatus::signalled);
  EXPECT_EQ(w.seq, 1u);
  EXPECT_EQ(trig.last_edge(), t1);
  // A waiter blocked before the edge is woken by it (no sleep: the edge is injected once the
  // waiter has started; if it injects before the wait begins the edge is simply pending).
  std::atomic<std::uint64_t> seen{0};
  std::thread waiter([&] { seen = src.wait(1, monotonic_now() + 10s).seq; });
  gpio->inject_edge(0, 22, monotonic_now());
  waiter.join();
  EXPECT_EQ(seen.load(), 2u);
}

TEST(GpioNoAllocation, HotCallsNeverAllocate) {
  auto gpio = std::make_shared<FakeGpio>();
  auto set = GpioSet::open(demo_config(), gpio);
  ASSERT_TRUE(set);
  ActivityPin* pin = set->pin("Avoid_Fr");
  auto& trig = *set->triggers.at("front");
  gpio->inject_edge(0, 22, monotonic_now());
  (void)trig.wait(0, monotonic_now() + 1s);  // the fake's first wait may create its queue node
  const auto before = reflex::test::allocations();
  std::uint64_t raised = 0;
  for (int i = 0; i < 1000; ++i) {
    ActivityPin::Scope s(pin);
    auto r = set->alarm->report(static_cast<unsigned>(i & 1), (i % 7) < 3 ? 0.2f : 2.0f);
    raised += r && *r;
  }
  EXPECT_EQ(reflex::test::allocations(), before);
  EXPECT_GT(raised, 0u);
}
