// reflex-sim: run the synthetic field and write N frames of each camera as PNG (YUYV converted
// to BGR with OpenCV) plus the ground truth as JSON, so a person can look at the field.
//   reflex-sim --frames 20 --every 10 --out /tmp/sim            (table for people)
//   reflex-sim --frames 20 --json                               (summary as JSON on stdout)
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

#include "linux_side/sim/simulator.hpp"
#include "linux_side/sim/truth_json.hpp"

using namespace reflex;
using namespace reflex::sim;

int main(int argc, char** argv) {
  CLI::App app{"reflex-sim: write synthetic front/omni frames as PNG and their ground truth as JSON"};
  std::string config = "config/sim.yaml", out = "sim-out";
  int frames = 10, every = 10, width = 320, height = 240;
  double period_ms = 50;
  long long seed = -1;
  bool json = false, no_png = false;
  app.add_option("-c,--config", config, "simulation config (names the field and camera files)")->capture_default_str();
  app.add_option("-n,--frames", frames, "frames to write per camera")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--every", every, "world steps between written frames")->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--period-ms", period_ms, "simulated time per step")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
  app.add_option("-W,--width", width, "image width (even, <= 1280)")->capture_default_str();
  app.add_option("-H,--height", height, "image height (<= 960)")->capture_default_str();
  app.add_option("--seed", seed, "override the config's seed");
  app.add_option("-o,--out", out, "output folder")->capture_default_str();
  app.add_flag("--no-png", no_png, "truth only");
  app.add_flag("--json", json, "print the summary as JSON");
  CLI11_PARSE(app, argc, argv);

  auto spec = load_sim(config);
  if (!spec) {
    std::fprintf(stderr, "reflex-sim: %s\n", spec.error().message.c_str());
    return 1;
  }
  if (seed >= 0) spec->seed = static_cast<std::uint64_t>(seed);
  auto sim = Simulator::load(*spec, config, width, height);
  if (!sim) {
    std::fprintf(stderr, "reflex-sim: %s\n", sim.error().message.c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "reflex-sim: cannot create %s: %s\n", out.c_str(), ec.message().c_str());
    return 1;
  }

  std::vector<std::uint8_t> buf(sim->frame_bytes());
  nlohmann::json truth = nlohmann::json::array();
  int ball_front = 0, ball_omni = 0;
  double render_s[2] = {0, 0};
  long renders = 0;
  const auto dt = std::chrono::duration_cast<Duration>(std::chrono::duration<double, std::milli>(period_ms));
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < every; ++k) sim->step(dt);
    for (CameraId cam : {CameraId::front, CameraId::omni}) {
      const auto t0 = std::chrono::steady_clock::now();
      if (auto e = sim->render(cam, buf); e != RenderError::ok) {
        std::fprintf(stderr, "reflex-sim: render: %s\n", to_string(e));
        return 1;
      }
      render_s[static_cast<int>(cam)] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!no_png) {
        cv::Mat yuyv(sim->height(), sim->width(), CV_8UC2, buf.data());
        cv::Mat bgr;
        cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
        char name[64];
        std::snprintf(name, sizeof name, "%s_%04d.png", to_string(cam), f);
        cv::imwrite((std::filesystem::path(out) / name).string(), bgr);
      }
    }
    ++renders;
    const auto& t = sim->truth();
    ball_front += t.ball().in(CameraId::front).visible ? 1 : 0;
    ball_omni += t.ball().in(CameraId::omni).visible ? 1 : 0;
    truth.push_back(to_json(t));
    if (!json && (f % 10 == 9 || f + 1 == frames)) std::fprintf(stderr, "\rframes %d/%d", f + 1, frames);
  }
  if (!json) std::fprintf(stderr, "\n");
  const auto truth_path = (std::filesystem::path(out) / "truth.json").string();
  std::ofstream(truth_path) << truth.dump(1) << "\n";

  const double ms_front = 1e3 * render_s[0] / static_cast<double>(renders);
  const double ms_omni = 1e3 * render_s[1] / static_cast<double>(renders);
  if (json) {
    nlohmann::json s{{"frames", frames},           {"width", sim->width()},        {"height", sim->height()},
                     {"seed", spec->seed},         {"out", out},                   {"truth", truth_path},
                     {"ball_visible_front", ball_front}, {"ball_visible_omni", ball_omni},
                     {"render_ms_front", ms_front}, {"render_ms_omni", ms_omni}};
    std::cout << s.dump(2) << "\n";
  } else {
    std::printf("reflex-sim  %dx%d  seed %llu  %d frames every %d steps of %.0f ms\n", sim->width(), sim->height(),
                static_cast<unsigned long long>(spec->seed), frames, every, period_ms);
    std::printf("  %-28s %s\n", "output", out.c_str());
    std::printf("  %-28s %s\n", "ground truth", truth_path.c_str());
    std::printf("  %-28s %d / %d\n", "ball visible (front)", ball_front, frames);
    std::printf("  %-28s %d / %d\n", "ball visible (omni)", ball_omni, frames);
    std::printf("  %-28s %.2f ms\n", "mean render (front)", ms_front);
    std::printf("  %-28s %.2f ms\n", "mean render (omni)", ms_omni);
  }
  return 0;
}
