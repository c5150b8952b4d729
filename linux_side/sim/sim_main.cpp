// reflex-sim: run the synthetic field and write N frames of each camera as PNG (YUYV converted
// to BGR in the frames' colour range) plus the ground truth as JSON, so a person can look at the
// field; --patches writes calibration patches (reflex-calibrate's format) of one camera from the
// truth's surface labels, numbered as the robot's synthetic source numbers its frames.
//   reflex-sim --frames 20 --every 10 --out /tmp/sim            (table for people)
//   reflex-sim --frames 20 --json                               (summary as JSON on stdout)
//   reflex-sim --frames 12 --every 15 --patches front.patches.yaml --patches-camera front
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "linux_side/capture/colour_range.hpp"
#include "linux_side/sim/simulator.hpp"
#include "linux_side/sim/truth_json.hpp"
#include "linux_side/vision/calibrate/patches.hpp"

using namespace reflex;
using namespace reflex::sim;

namespace {
// What a person paints a labelled pixel as: a colour class, or none (the hall floor and walls,
// the things people left there: must be no class). False: not painted this way (the ball is
// painted as a disc).
bool paint_class(const FrameTruth& truth, std::uint8_t label, vision::ColourClass& c, bool& none, bool& post) {
  using vision::ColourClass;
  int obj = -1;
  none = post = false;
  switch (Simulator::surface_of(label, &obj)) {
    case Surface::floor:
    case Surface::background:
    case Surface::clutter: none = true; return true;
    case Surface::carpet: c = ColourClass::field; return true;
    case Surface::line: c = ColourClass::line; return true;
    case Surface::object:
      switch (truth.objects[static_cast<std::size_t>(obj)].kind) {
        case ObjectKind::ball: return false;
        case ObjectKind::blue_post: post = true; [[fallthrough]];
        case ObjectKind::blue_goal: c = ColourClass::blue; return true;
        case ObjectKind::yellow_post: post = true; [[fallthrough]];
        case ObjectKind::yellow_goal: c = ColourClass::yellow; return true;
        case ObjectKind::robot: c = ColourClass::obstacle; return true;
      }
      return false;
    default: return false;
  }
}

// Patches of what a person would paint: small squares well inside each surface (a pixel's class
// by its label); a corner post, 2-6 px wide from a few metres on, as a one-pixel strip down the
// middle of its run in a row (what it looks like there: blended with what stands behind it, as a
// person painting it would take it); the ball as a disc over its visible part. Frame `index`.
void add_patches(const Simulator& sim, CameraId cam, int index, vision::calibrate::PatchSet& ps) {
  const int w = sim.width(), h = sim.height();
  const auto labels = sim.labels(cam);
  const auto& truth = sim.truth();
  const auto at = [&](int x, int y) { return labels[static_cast<std::size_t>(y * w + x)]; };
  const int k = std::max(2, w / 160), step = 6 * k;
  int count[vision::kColourClassCount + 1] = {};
  const auto add = [&](vision::ColourClass c, bool none, int x0, int y0, int x1, int y1) {
    vision::calibrate::Patch p;
    p.cls = c;
    p.none = none;
    p.frame = index;
    p.points = {{double(x0), double(y0)}, {double(x1), double(y1)}};
    ps.patches.push_back(p);
  };
  for (int y = k + 1; y + k + 1 < h; y += step / 2) {
    for (int x = k + 1 + (y / (step / 2)) % 2 * (step / 2); x + k + 1 < w; x += step) {
      vision::ColourClass c{};
      bool none = false, post = false;
      if (!paint_class(truth, at(x, y), c, none, post) || post) continue;
      const int slot = none ? vision::kColourClassCount : static_cast<int>(c);
      if (count[slot] >= 16) continue;
      bool uniform = true;
      for (int dy = -k - 1; dy <= k + 1 && uniform; ++dy)
        for (int dx = -k - 1; dx <= k + 1 && uniform; ++dx) uniform = at(x + dx, y + dy) == at(x, y);
      if (!uniform) continue;
      ++count[slot];
      add(c, none, x - k, y - k, x + k, y + k);
    }
    for (int x = 0; x < w;) {  // posts: every run of a post's label in this row
      const std::uint8_t l = at(x, y);
      int x1 = x;
      while (x1 + 1 < w && at(x1 + 1, y) == l) ++x1;
      vision::ColourClass c{};
      bool none = false, post = false;
      const int cx = (x + x1) / 2;
      x = x1 + 1;
      if (!paint_class(truth, l, c, none, post) || !post || count[static_cast<int>(c)] >= 16) continue;
      bool uniform = true;
      for (int dy = -k - 1; dy <= k + 1 && uniform; ++dy) uniform = at(cx, y + dy) == l;
      if (!uniform) continue;
      ++count[static_cast<int>(c)];
      add(c, false, cx, y - k, cx, y + k);
    }
  }
  const auto& b = truth.ball().in(cam);
  if (b.pixels >= 12 && b.centre_projects) {
    vision::calibrate::Patch p;
    p.shape = vision::calibrate::Patch::Shape::circle;
    p.cls = vision::ColourClass::ball;
    p.frame = index;
    p.points = {{b.centroid.u, b.centroid.v}};
    p.radius = 0.75 * std::sqrt(b.pixels / 3.14159265);
    ps.patches.push_back(p);
  }
}
// The command line.
struct Args {
  std::string config = "config/sim.yaml", out = "sim-out";
  int frames = 10, every = 10, width = 320, height = 240;
  double period_ms = 50;
  long long seed = -1;
  bool json = false, no_png = false;
  std::string patches, patches_camera = "front";
};

void add_options(CLI::App& app, Args& a) {
  app.add_option("-c,--config", a.config, "simulation config (names the field and camera files)")->capture_default_str();
  app.add_option("-n,--frames", a.frames, "frames to write per camera")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--every", a.every, "world steps between written frames")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--period-ms", a.period_ms, "simulated time per step")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
  app.add_option("-W,--width", a.width, "image width (even, <= 1280)")->capture_default_str();
  app.add_option("-H,--height", a.height, "image height (<= 960)")->capture_default_str();
  app.add_option("--seed", a.seed, "override the config's seed");
  app.add_option("-o,--out", a.out, "output folder")->capture_default_str();
  app.add_flag("--no-png", a.no_png, "truth only");
  app.add_option("--patches", a.patches, "write calibration patches of the rendered frames (reflex-calibrate --patches)");
  app.add_option("--patches-camera", a.patches_camera, "camera of the patches: front | omni")->capture_default_str();
  app.add_flag("--json", a.json, "print the summary as JSON");
}

// What the run saw, for the summary.
struct Summary {
  int ball_front = 0, ball_omni = 0;
  double ms_front = 0, ms_omni = 0;
  std::string truth_path;
};

void print_summary(const Args& a, const Simulator& sim, const SimSpec& spec, const Summary& r) {
  if (a.json) {
    nlohmann::json s{{"frames", a.frames},           {"width", sim.width()},        {"height", sim.height()},
                     {"seed", spec.seed},         {"out", a.out},                   {"truth", r.truth_path},
                     {"ball_visible_front", r.ball_front}, {"ball_visible_omni", r.ball_omni},
                     {"render_ms_front", r.ms_front}, {"render_ms_omni", r.ms_omni}};
    std::cout << s.dump(2) << "\n";
    return;
  }
  std::printf("reflex-sim  %dx%d  seed %llu  %d frames every %d steps of %.0f ms\n", sim.width(), sim.height(),
              static_cast<unsigned long long>(spec.seed), a.frames, a.every, a.period_ms);
  std::printf("  %-28s %s\n", "output", a.out.c_str());
  std::printf("  %-28s %s\n", "ground truth", r.truth_path.c_str());
  std::printf("  %-28s %d / %d\n", "ball visible (front)", r.ball_front, a.frames);
  std::printf("  %-28s %d / %d\n", "ball visible (omni)", r.ball_omni, a.frames);
  std::printf("  %-28s %.2f ms\n", "mean render (front)", r.ms_front);
  std::printf("  %-28s %.2f ms\n", "mean render (omni)", r.ms_omni);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reflex-sim: write synthetic front/omni frames as PNG and their ground truth as JSON"};
  Args a;
  add_options(app, a);
  CLI11_PARSE(app, argc, argv);

  auto spec = load_sim(a.config);
  if (!spec) {
    std::fprintf(stderr, "reflex-sim: %s\n", spec.error().message.c_str());
    return 1;
  }
  if (a.seed >= 0) spec->seed = static_cast<std::uint64_t>(a.seed);
  auto sim = Simulator::load(*spec, a.config, a.width, a.height);
  if (!sim) {
    std::fprintf(stderr, "reflex-sim: %s\n", sim.error().message.c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) {
    std::fprintf(stderr, "reflex-sim: cannot create %s: %s\n", a.out.c_str(), ec.message().c_str());
    return 1;
  }

  std::vector<std::uint8_t> buf(sim->frame_bytes());
  vision::calibrate::PatchSet ps;
  ps.width = sim->width();
  ps.height = sim->height();
  nlohmann::json truth = nlohmann::json::array();
  int ball_front = 0, ball_omni = 0;
  double render_s[2] = {0, 0};
  long renders = 0;
  const auto dt = std::chrono::duration_cast<Duration>(std::chrono::duration<double, std::milli>(a.period_ms));
  for (int f = 0; f < a.frames; ++f) {
    for (int k = 0; k < a.every; ++k) sim->step(dt);
    for (CameraId cam : {CameraId::front, CameraId::omni}) {
      const auto t0 = std::chrono::steady_clock::now();
      if (auto e = sim->render(cam, buf); e != RenderError::ok) {
        std::fprintf(stderr, "reflex-sim: render: %s\n", to_string(e));
        return 1;
      }
      render_s[static_cast<int>(cam)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      // The robot's synthetic source renders its frame n after n steps: this is frame (f + 1) * every.
      if (!a.patches.empty() && a.patches_camera == to_string(cam)) add_patches(*sim, cam, (f + 1) * a.every, ps);
      if (!a.no_png) {
        const cv::Mat bgr = capture::yuyv_to_bgr(buf.data(), sim->width(), sim->height(),
                                                 static_cast<std::size_t>(sim->width()) * 2, spec->effects.colour_range);
        char name[64];
        std::snprintf(name, sizeof name, "%s_%04d.png", to_string(cam), f);
        cv::imwrite((std::filesystem::path(a.out) / name).string(), bgr);
      }
    }
    ++renders;
    const auto& t = sim->truth();
    ball_front += t.ball().in(CameraId::front).visible ? 1 : 0;
    ball_omni += t.ball().in(CameraId::omni).visible ? 1 : 0;
    truth.push_back(to_json(t));
    if (!a.json && (f % 10 == 9 || f + 1 == a.frames)) std::fprintf(stderr, "\rframes %d/%d", f + 1, a.frames);
  }
  if (!a.json) std::fprintf(stderr, "\n");
  if (!a.patches.empty()) {
    if (auto r = vision::calibrate::save_patches(ps, a.patches); !r) {
      std::fprintf(stderr, "reflex-sim: %s\n", r.error().message.c_str());
      return 1;
    }
  }
  const auto truth_path = (std::filesystem::path(a.out) / "truth.json").string();
  std::ofstream(truth_path) << truth.dump(1) << "\n";

  Summary sum{ball_front, ball_omni, 1e3 * render_s[0] / static_cast<double>(renders),
              1e3 * render_s[1] / static_cast<double>(renders), truth_path};
  print_summary(a, *sim, *spec, sum);
  return 0;
}
