// bench_vision: our YMP classification and ball search against the OpenCV way of doing the same
// job, in one run. Frames: a field with lines and robots but no ball (the tracker's worst case: the
// candidate search covers the whole grid). Ratios are printed by tests/bench/vision/run.sh.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/region_tracker.hpp"
#include "tests/linux_side/vision/paint.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

namespace {
// A field without a ball: carpet, lines, two robots, a goal.
const Image& frame(int w, int h) {
  static Image small, large;
  Image& im = w == 320 ? small : large;
  if (im.width == w) return im;
  Scene s(w, h, kField);
  const double k = w / 320.0;
  rect(s, 0, 0, w - 1, static_cast<int>(40 * k), kGrey);
  segment(s, 0, 90 * k, w - 1, 80 * k, 1.5 * k, kLine);
  segment(s, 60 * k, h - 1, 160 * k, 90 * k, 2 * k, kLine);
  rect(s, static_cast<int>(120 * k), static_cast<int>(25 * k), static_cast<int>(200 * k), static_cast<int>(55 * k), kBlue);
  rect(s, static_cast<int>(30 * k), static_cast<int>(100 * k), static_cast<int>(70 * k), static_cast<int>(150 * k), kBlack);
  rect(s, static_cast<int>(230 * k), static_cast<int>(120 * k), static_cast<int>(280 * k), static_cast<int>(190 * k), kBlack);
  im = s.yuyv();
  return im;
}

void BM_Classify(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = w * 3 / 4;
  const Image& im = frame(w, h);
  std::vector<ClassMask> out(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  for (auto _ : st) {
    for (int y = 0; y < h; ++y) default_table().classify_yuyv_row(im.view().row(y), w, out.data() + static_cast<std::size_t>(y) * static_cast<std::size_t>(w));
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * w * h);  // items = pixels
  st.counters["pixels_per_ns"] = benchmark::Counter(static_cast<double>(w * h) * static_cast<double>(st.iterations()) / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Classify)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

// Our ball search from an unknown position on a frame without a ball: the full candidate grid.
void BM_BallSearchAbsent(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = w * 3 / 4;
  RegionParams p;
  region_params_for("ball_front", p);
  p.candidate_step = static_cast<int>(st.range(1));
  auto t = std::move(*RegionTracker::create(p, w, h, default_table(), nullptr));
  const Image& im = frame(w, h);
  ObjectResult r;
  TrackerState next;
  for (auto _ : st) {
    t->find(im.view(), {}, TrackerState{}, r, next);
    benchmark::DoNotOptimize(r);
  }
  if (r.found) st.SkipWithError("a ball was found in a frame without one");
  st.counters["pixels_visited"] = r.pixels_visited;
}
BENCHMARK(BM_BallSearchAbsent)->ArgsProduct({{320, 640}, {2, 1}})->ArgNames({"w", "step"})->Unit(benchmark::kMicrosecond);

// The OpenCV way: YUYV -> BGR -> HSV, inRange per colour, connected components of the ball mask.
// colours = 1: only the ball's range (the same job as our ball search); 6: every class.
void BM_OpenCvPipeline(benchmark::State& st) {
  const int w = static_cast<int>(st.range(0)), h = w * 3 / 4;
  const int colours = static_cast<int>(st.range(1));
  const int threads = static_cast<int>(st.range(2));
  const int before = cv::getNumThreads();
  cv::setNumThreads(threads);  // 1: one core, like our search; 0: OpenCV's default (all cores)
  const Image& im = frame(w, h);
  const cv::Mat yuyv(h, w, CV_8UC2, const_cast<std::uint8_t*>(im.bytes.data()));
  cv::Mat bgr, hsv, labels, stats, centroids;
  std::vector<cv::Mat> masks(static_cast<std::size_t>(colours));
  // Hue ranges (OpenCV hue 0..180) roughly equivalent to the YMP classes.
  const cv::Scalar lo[6] = {{5, 120, 60}, {45, 60, 40}, {0, 0, 180}, {100, 100, 30}, {22, 100, 80}, {0, 0, 0}};
  const cv::Scalar hi[6] = {{20, 255, 255}, {85, 255, 200}, {180, 40, 255}, {130, 255, 255}, {35, 255, 255}, {180, 255, 50}};
  int components = 0;
  for (auto _ : st) {
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
    for (int c = 0; c < colours; ++c) cv::inRange(hsv, lo[c], hi[c], masks[static_cast<std::size_t>(c)]);
    components = cv::connectedComponentsWithStats(masks[0], labels, stats, centroids, 8, CV_32S);
    benchmark::DoNotOptimize(components);
  }
  cv::setNumThreads(before);
  st.counters["components"] = components;
}
BENCHMARK(BM_OpenCvPipeline)
    ->ArgsProduct({{320, 640}, {1, 6}, {1, 0}})
    ->ArgNames({"w", "colours", "threads"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
