// reflex-vision-eval: run the trackers on the synthetic field and compare with its ground truth;
// prints a table (or --json) and writes annotated debug PNGs (--png DIR) or shows them live.
//   reflex-vision-eval --seeds 1,2,3 --frames 500 --png /tmp/vision
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "linux_side/vision/tool/sim_eval.hpp"

int main(int argc, char** argv) {
  using namespace reflex::vision;
  CLI::App app{"reflex-vision-eval: trackers vs the synthetic field's ground truth"};
  eval::Options o;
  std::string colours;
  bool json = false;
  app.add_option("-c,--sim", o.sim_yaml, "simulator config")->capture_default_str();
  app.add_option("--colours", colours, "colour calibration (default: built-in, = config/colours.yaml)");
  app.add_option("--seeds", o.seeds, "seeds, one run each")->delimiter(',');
  app.add_option("-n,--frames", o.frames, "frames per seed")->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--steps", o.steps_per_frame, "world steps between frames")->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("-W,--width", o.width, "image width")->capture_default_str();
  app.add_option("-H,--height", o.height, "image height")->capture_default_str();
  app.add_option("--noise", o.noise_sigma, "sensor noise sigma (default: the sim file's)");
  app.add_option("--png", o.png_dir, "write annotated frames (front + omni) into this folder");
  app.add_option("--png-every", o.png_every, "frames between PNGs")->capture_default_str();
  app.add_option("--png-failures", o.png_failures, "PNGs of failures per object (missed or false)")->capture_default_str();
  app.add_flag("--show", o.show, "live window of the annotated front camera (needs $DISPLAY; ignored without)");
  app.add_flag("--json", json, "print JSON instead of the table");
  CLI11_PARSE(app, argc, argv);
  if (!colours.empty()) {
    auto c = load_colour_config(colours);
    if (!c) {
      std::fprintf(stderr, "reflex-vision-eval: %s\n", c.error().message.c_str());
      return 1;
    }
    o.colours = *c;
  }
  o.progress = !json;
  auto r = eval::run(o);
  if (!r) {
    std::fprintf(stderr, "reflex-vision-eval: %s\n", r.error().message.c_str());
    return 1;
  }
  std::cout << (json ? eval::to_json(*r) + "\n" : eval::to_table(*r));
  return 0;
}
