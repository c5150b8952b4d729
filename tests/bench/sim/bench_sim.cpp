// bench_sim: cost of rendering one synthetic frame per camera at 320x240 and 640x480 (the world
// advances 50 ms between frames, so the scene changes as in a run), and of one world step.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <vector>

#include "linux_side/sim/simulator.hpp"

using namespace reflex::sim;

namespace {

Simulator make(int w, int h) {
  auto s = Simulator::load(REFLEX_SOURCE_DIR "/config/sim.yaml", w, h);
  if (!s) {
    std::fprintf(stderr, "bench_sim: %s\n", s.error().message.c_str());
    std::abort();
  }
  return std::move(*s);
}

void BM_Render(benchmark::State& state) {
  const auto cam = static_cast<CameraId>(state.range(0));
  const int w = static_cast<int>(state.range(1)), h = static_cast<int>(state.range(2));
  Simulator sim = make(w, h);
  std::vector<std::uint8_t> buf(sim.frame_bytes());
  int visible = 0;
  for (auto _ : state) {
    state.PauseTiming();
    sim.step(std::chrono::milliseconds(50));
    state.ResumeTiming();
    if (sim.render(cam, buf) != RenderError::ok) state.SkipWithError("render failed");
    benchmark::DoNotOptimize(buf.data());
    visible += sim.truth().ball().in(cam).visible ? 1 : 0;
  }
  state.SetLabel(std::string(to_string(cam)) + " " + std::to_string(w) + "x" + std::to_string(h));
  state.counters["px/s"] = benchmark::Counter(static_cast<double>(w) * h, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ball_visible"] = static_cast<double>(visible) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_Render)
    ->Args({0, 320, 240})
    ->Args({1, 320, 240})
    ->Args({0, 640, 480})
    ->Args({1, 640, 480})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0);

void BM_Step(benchmark::State& state) {
  Simulator sim = make(320, 240);
  for (auto _ : state) {
    sim.step(std::chrono::milliseconds(50));
    benchmark::DoNotOptimize(&sim.truth());
  }
}
BENCHMARK(BM_Step)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
