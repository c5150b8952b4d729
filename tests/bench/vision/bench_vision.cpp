// bench_vision: our YMP classification and the robot's ball detector (make_tracker("ball_front")
// with the front camera's ground model, from an unknown position) against the OpenCV way of doing
// the same job, frame by frame, in one run. Frames: a field without a ball (the whole grid is
// searched), with a near and a far ball, and the detector's worst cases: an all-orange frame
// (one huge candidate), orange specks everywhere (a candidate in every grid cell) and sensor noise
// sigma 16. Per-frame ratios, and the smallest of them, are printed by tests/bench/vision/run.sh.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "linux_side/vision/ball_detector.hpp"
#include "linux_side/vision/camera_assets.hpp"
#include "linux_side/vision/tracker_registry.hpp"

#include "linux_side/vision/colour_config.hpp"
#include "tests/linux_side/vision/paint.hpp"

using namespace reflex::vision;
using namespace reflex::vision::test;

namespace {
// A field without a ball: carpet, lines, two robots, a goal.
Scene field(int w, int h) {
  Scene s(w, h, kField);
  const double k = w / 320.0;
  rect(s, 0, 0, w - 1, static_cast<int>(40 * k), kGrey);
  segment(s, 0, 90 * k, w - 1, 80 * k, 1.5 * k, kLine);
  segment(s, 60 * k, h - 1, 160 * k, 90 * k, 2 * k, kLine);
  rect(s, static_cast<int>(120 * k), static_cast<int>(25 * k), static_cast<int>(200 * k), static_cast<int>(55 * k), kBlue);
  rect(s, static_cast<int>(30 * k), static_cast<int>(100 * k), static_cast<int>(70 * k), static_cast<int>(150 * k), kBlack);
  rect(s, static_cast<int>(230 * k), static_cast<int>(120 * k), static_cast<int>(280 * k), static_cast<int>(190 * k), kBlack);
  return s;
}

enum FrameKind { kAbsent, kNearBall, kFarBall, kAllOrange, kSpecks, kNoise16, kFrameKinds };
const char* const kFrameNames[kFrameKinds] = {"absent", "near_ball", "far_ball", "all_orange", "specks", "noise16"};

// `radius(u, v)`: the image radius a ball has at (u, v) (the detector's own ground model), so the
// painted balls have the size the camera would see there.
template <class Radius>
Scene scene_of(FrameKind kind, int w, int h, Radius radius) {
  const double k = w / 320.0;
  Scene s = kind == kAllOrange ? Scene(w, h, kBall) : field(w, h);
  const double near_u = 170 * k, near_v = 0.8 * h, far_u = 210 * k, far_v = 0.4 * h;
  if (kind == kNearBall || kind == kNoise16) disc(s, near_u, near_v, radius(near_u, near_v), kBall);
  if (kind == kFarBall) disc(s, far_u, far_v, radius(far_u, far_v), kBall);
  if (kind == kSpecks)  // an orange pixel pair every 6 px in every 6th row: a candidate per grid cell
    for (int y = 0; y < h; y += 6)
      for (int x = (y / 6) % 2 * 3; x + 1 < w; x += 6) put(s, x, y, kBall), put(s, x + 1, y, kBall);
  if (kind == kNoise16) {
    std::mt19937 rng(16);
    std::normal_distribution<double> n(0, 16);
    auto add = [&](std::uint8_t c, double sd) { return static_cast<std::uint8_t>(std::clamp(c + n(rng) * sd, 0.0, 255.0)); };
    for (auto& p : s.px) p = Yuv{add(p.y, 1.0), add(p.u, 0.75), add(p.v, 0.75)};
  }
  return s;
}

// The robot's front ball detector (make_tracker("ball_front")) for w x 3/4 w frames, with the front
// camera's ground model scaled to the size, on the painted palette's colour table; made once.
Tracker* front_ball(int w) {
  struct Made {
    reflex::Result<CameraAssets> cam = reflex::Unexpected<reflex::Error>{reflex::Error{}};
    std::unique_ptr<Tracker> tracker;
  };
  static Made made[2];
  Made& m = made[w == 320 ? 0 : 1];
  if (m.tracker) return m.tracker.get();
  const int h = w * 3 / 4;
  m.cam = load_camera_assets("front", REFLEX_SOURCE_DIR "/config/cameras/front.yaml", w, h, REFLEX_SOURCE_DIR "/config/colours.yaml");
  if (!m.cam || !m.cam->ground) return nullptr;
  auto t = make_tracker("ball_front", TrackerSetup{w, h, &default_table(), m.cam->ground.get()});
  if (t) m.tracker = std::move(*t);
  return m.tracker.get();
}

const Image& frame(int w, int h, FrameKind kind = kAbsent) {
  static Image cache[2][kFrameKinds];
  Image& im = cache[w == 320 ? 0 : 1][kind];
  if (im.width != w) {
    const auto* d = dynamic_cast<const BallDetector*>(front_ball(w));
    auto r = [&](double u, double v) { return d ? static_cast<double>(d->expected_radius(static_cast<float>(u), static_cast<float>(v))) : h / 20.0; };
    im = scene_of(kind, w, h, r).yuyv();
  }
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

// The robot's front ball detector from an unknown position (TrackerState{}: the whole search).
void BM_BallSearch(benchmark::State& st) {
  const auto kind = static_cast<FrameKind>(st.range(0));
  const int w = static_cast<int>(st.range(1)), h = w * 3 / 4;
  Tracker* t = front_ball(w);
  if (!t) return st.SkipWithError("config/cameras/front.yaml: no ground model, or no ball_front tracker");
  const Image& im = frame(w, h, kind);
  TrackOutput out;
  for (auto _ : st) {
    (void)t->track(im.view(), {}, TrackerState{}, out);
    benchmark::DoNotOptimize(out);
  }
  st.SetLabel(kFrameNames[kind]);
  const bool should_find = kind == kNearBall || kind == kFarBall || kind == kNoise16;
  if (!should_find && kind != kAllOrange && out.object.found) st.SkipWithError("a ball was found in a frame without one");
  st.counters["found"] = out.object.found;
  st.counters["pixels_visited"] = out.object.pixels_visited;
  st.counters["budget_hit"] = (out.object.flags & kBallBudgetHit) != 0;
}
BENCHMARK(BM_BallSearch)
    ->ArgsProduct({{kAbsent, kNearBall, kFarBall, kAllOrange, kSpecks, kNoise16}, {320, 640}})
    ->ArgNames({"frame", "w"})
    ->Unit(benchmark::kMicrosecond);

// The OpenCV way: YUYV -> BGR -> HSV, inRange per colour, connected components of the ball mask.
// colours = 1: only the ball's range (the same job as our ball search); 6: every class.
void BM_OpenCvPipeline(benchmark::State& st) {
  const auto kind = static_cast<FrameKind>(st.range(0));
  const int w = static_cast<int>(st.range(1)), h = w * 3 / 4;
  const int colours = static_cast<int>(st.range(2));
  const int threads = static_cast<int>(st.range(3));
  const int before = cv::getNumThreads();
  cv::setNumThreads(threads);  // 1: one core, like our search; 0: OpenCV's default (all cores)
  const Image& im = frame(w, h, kind);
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
  st.SetLabel(kFrameNames[kind]);
  st.counters["components"] = components;
}
// Every frame against the one-thread, ball-colour chain (the same job); on the ball-free field also
// all six colours and OpenCV's default thread count.
BENCHMARK(BM_OpenCvPipeline)
    ->ArgsProduct({{kAbsent, kNearBall, kFarBall, kAllOrange, kSpecks, kNoise16}, {320, 640}, {1}, {1}})
    ->ArgNames({"frame", "w", "colours", "threads"})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvPipeline)
    ->ArgsProduct({{kAbsent}, {320, 640}, {1, 6}, {0}})
    ->ArgNames({"frame", "w", "colours", "threads"})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
