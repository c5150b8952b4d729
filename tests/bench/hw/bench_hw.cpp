// bench_hw: per-call cost of the GPIO hot calls a hard task makes and of one V4L2 frame through
// the capture source (fake backends: what reflex adds on top of the kernel's ioctl).
#include <benchmark/benchmark.h>

#include "linux_side/capture/v4l2_fake.hpp"
#include "linux_side/capture/v4l2_source.hpp"
#include "linux_side/hw/gpio.hpp"
#include "linux_side/hw/gpio_fake.hpp"

using namespace reflex;

static void BM_AlarmReportNoChange(benchmark::State& st) {
  auto gpio = std::make_shared<hw::FakeGpio>();
  auto a = hw::ObstacleAlarm::create(gpio, hw::GpioConfig::Alarm{{"gpiochip0", 1, false}, 0.5f, 0.55f}, 2);
  for (auto _ : st) benchmark::DoNotOptimize(a.value()->report(0, 2.0f));
}
BENCHMARK(BM_AlarmReportNoChange);

static void BM_AlarmReportToggle(benchmark::State& st) {
  // Every call drives the line (the fake's fixed write log stops recording after 4096: no effect on cost).
  auto gpio = std::make_shared<hw::FakeGpio>();
  auto a = hw::ObstacleAlarm::create(gpio, hw::GpioConfig::Alarm{{"gpiochip0", 1, false}, 0.5f, 0.55f}, 2);
  bool near = false;
  for (auto _ : st) {
    near = !near;
    benchmark::DoNotOptimize(a.value()->report(0, near ? 0.2f : 2.0f));
  }
}
BENCHMARK(BM_AlarmReportToggle);

static void BM_V4l2NextFrame320x240(benchmark::State& st) {
  auto dev = std::make_shared<capture::FakeV4l2>();
  capture::V4l2Config c;
  c.device = "/dev/video0";
  auto src = capture::V4l2Source::open(c, dev);
  if (!src || !(*src)->start()) {
    st.SkipWithError("open failed");
    return;
  }
  std::vector<std::uint8_t> buf((*src)->format().bytes());
  for (auto _ : st) {
    // Timed: poll + DQBUF (the fake fills the 150 KiB buffer there, like a DMA would not) + copy + QBUF.
    dev->push(capture::FakeV4l2::Event::frame);
    auto m = (*src)->next(buf, std::chrono::milliseconds(10));
    benchmark::DoNotOptimize(m);
  }
  st.SetBytesProcessed(static_cast<std::int64_t>(st.iterations()) * static_cast<std::int64_t>(buf.size()));
}
BENCHMARK(BM_V4l2NextFrame320x240);

BENCHMARK_MAIN();
