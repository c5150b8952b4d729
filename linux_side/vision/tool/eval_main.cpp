// reflex-vision-eval: run the robot's vision (the pipeline's assets and task runners, from
// config/robot.yaml) on the synthetic field and compare with its ground truth, next to a naive
// OpenCV ball detector; prints a table (or --json), writes annotated debug PNGs (--png DIR) or
// shows them live; --sweep runs every camera effect and noise level at 320x240 and 640x480.
//   reflex-vision-eval --seeds 1,2,3 --frames 500 --png /tmp/vision
//   reflex-vision-eval --sweep --frames 300
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "linux_side/vision/tool/sim_eval.hpp"

int main(int argc, char** argv) {
  using namespace reflex::vision;
  CLI::App app{"reflex-vision-eval: the robot's vision vs the synthetic field's ground truth"};
  eval::Options o;
  bool json = false, sweep = false, no_mask = false, no_naive = false;
  std::vector<int> sizes{320, 640};
  app.add_option("-c,--sim", o.sim_yaml, "simulator config")->capture_default_str();
  app.add_option("-r,--robot", o.robot_yaml, "robot config (cameras, colours, process table)")->capture_default_str();
  app.add_option("--colours", o.colours, "colour calibration instead of the robot's");
  app.add_option("--seeds", o.seeds, "seeds, one run each")->delimiter(',');
  app.add_option("-n,--frames", o.frames, "frames per seed")->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--steps", o.steps_per_frame, "world steps between frames")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("-W,--width", o.width, "image width")->capture_default_str();
  app.add_option("-H,--height", o.height, "image height")->capture_default_str();
  app.add_option("--noise", o.noise_sigma, "sensor noise sigma (default: the sim file's)");
  app.add_option("--robots", o.robots, "other robots on the field (default: the sim file's; 0: empty field)");
  app.add_flag("--no-self-mask", no_mask, "run the obstacle scans without the cameras' self masks");
  app.add_flag("--no-naive", no_naive, "skip the naive OpenCV detector");
  app.add_flag("--sweep", sweep, "every effect alone, then all with noise 0..16, at each --sizes width (4:3)");
  app.add_option("--sizes", sizes, "sweep widths")->delimiter(',');
  app.add_option("--rows", o.sweep_rows, "sweep only the rows whose name contains this (e.g. \"all\")");
  app.add_option("--png", o.png_dir, "write annotated frames (front + omni) into this folder");
  app.add_option("--png-every", o.png_every, "frames between PNGs")->capture_default_str();
  app.add_option("--png-failures", o.png_failures, "PNGs of failures (missed or false)")->capture_default_str();
  app.add_flag("--show", o.show, "live window of the annotated front camera (needs $DISPLAY; ignored without)");
  app.add_flag("--json", json, "print JSON instead of the table");
  CLI11_PARSE(app, argc, argv);
  o.self_mask = !no_mask;
  o.naive = !no_naive;
  o.progress = !json;
  if (sweep) {
    std::vector<std::pair<int, int>> wh;
    for (int w : sizes) wh.emplace_back(w, w * 3 / 4);
    auto rows = eval::run_sweep(o, wh);
    if (!rows) {
      std::fprintf(stderr, "reflex-vision-eval: %s\n", rows.error().message.c_str());
      return 1;
    }
    std::cout << (json ? eval::sweep_json(*rows) + "\n" : eval::sweep_table(*rows) + "\n" + eval::sweep_obstacle_table(*rows));
    return 0;
  }
  auto r = eval::run(o);
  if (!r) {
    std::fprintf(stderr, "reflex-vision-eval: %s\n", r.error().message.c_str());
    return 1;
  }
  std::cout << (json ? eval::to_json(*r) + "\n" : eval::to_table(*r));
  return 0;
}
