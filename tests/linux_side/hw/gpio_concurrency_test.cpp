// Two hard tasks (front, omni) reporting to one obstacle alarm at once: whatever the interleaving,
// the last value written to the line matches the combined state, with no lock between them.
#include <gtest/gtest.h>

#include <thread>

#include "linux_side/hw/gpio.hpp"
#include "linux_side/hw/gpio_fake.hpp"

using namespace reflex;
using namespace reflex::hw;

TEST(ObstacleAlarmConcurrency, LastWriteMatchesTheCombinedState) {
  for (int round = 0; round < 20; ++round) {
    auto gpio = std::make_shared<FakeGpio>();
    auto a = ObstacleAlarm::create(gpio, GpioConfig::Alarm{{"gpiochip0", 1, false}, 0.5f, 0.5f}, 2);
    ASSERT_TRUE(a);
    auto& alarm = **a;
    // Reporter 0 ends near on even rounds, reporter 1 ends clear: final state = (round even).
    auto run = [&](unsigned who, bool end_near) {
      for (int i = 0; i < 150; ++i) (void)alarm.report(who, (i & 1) ? 0.2f : 2.0f);
      (void)alarm.report(who, end_near ? 0.2f : 2.0f);
    };
    std::thread t0(run, 0u, round % 2 == 0), t1(run, 1u, false);
    t0.join();
    t1.join();
    ASSERT_GT(gpio->writes(), 0u);
    ASSERT_LT(gpio->writes(), FakeGpio::kMaxWrites);
    EXPECT_EQ(gpio->level(0, 1), round % 2 == 0) << "round " << round;
    EXPECT_EQ(alarm.raised(), round % 2 == 0);
  }
}
