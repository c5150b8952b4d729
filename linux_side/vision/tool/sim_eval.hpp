// Vision against the synthetic field's ground truth: runs the trackers on seeded simulator frames
// and counts detections, misses, false positives and position errors per object. Used by the
// ground-truth tests and by reflex-vision-eval (which also writes annotated PNGs). [non-rt]
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "linux_side/vision/colour_config.hpp"
#include "shared/error.hpp"

namespace reflex::vision::eval {

struct Options {
  std::string sim_yaml = "config/sim.yaml";
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int frames = 500;        // per seed
  int steps_per_frame = 1; // world steps of period_ms between evaluated frames
  double period_ms = 50;
  int width = 320, height = 240;
  double noise_sigma = -1;  // < 0: keep the sim file's
  ColourConfig colours = default_colour_config();
  std::string png_dir;      // empty: no PNGs
  int png_every = 100;      // frames between PNGs
  int png_failures = 20;    // PNGs of frames where a visible ball was missed (at most)
  bool progress = false;    // progress line on stderr
  bool show = false;        // live window of the front camera's annotated view, when a display exists
};

struct Rate {
  long n = 0, hit = 0;
  double rate() const { return n ? static_cast<double>(hit) / static_cast<double>(n) : 1.0; }
};

struct Report {
  long frames = 0;
  // Ball, per camera (0 front, 1 omni).
  struct Ball {
    Rate found_when_visible;   // visible and >= 4 px across in both directions
    Rate image_error_ok;       // of those found: |centre - truth centroid| <= 2 px
    Rate ground_error_ok;      // of those found with a ground position: error <= 10% of distance
    Rate silent_when_absent;   // not visible: no ball reported
    double mean_image_error_px = 0, max_image_error_px = 0;
    double mean_ground_error_rel = 0;
    double mean_pixels_visited_found = 0, mean_pixels_visited_absent = 0;
  } ball[2];
  struct Object {
    std::string name;
    Rate found_when_visible;   // visible with >= min_pixels and not cut by the image edge
    Rate silent_when_absent;   // not visible at all
    Rate position_ok;          // found: centre inside the truth's bbox grown by 2 px
  };
  std::vector<Object> objects;  // blue_goal, yellow_goal, blue_post, yellow_post (front)
  struct Obstacles {
    Rate robots_detected;      // robots whose nearest surface is inside the scanned ring/fan
    Rate hits_true;            // sector hits within 0.25 m of a robot's surface
    Rate distance_ok;          // detected robots: |sector distance - truth nearest| <= 0.15 m + 10%
    std::uint32_t cost_min = 0, cost_max = 0;  // pixel reads per scan
  } obstacles[2];
  struct Lines {
    Rate points_on_lines;      // line points within 0.1 m of a truth line sample
    Rate kind_agrees;          // classified points: straight <-> side/goal/centre/area, curved <-> circle/arc
    long frames_with_lines = 0;
    Rate kgoal_on_goal_line;   // KGoal found: its foot point within 0.15 m of the true goal line
    Rate kgoal_found_near;     // goal line samples seen, goal within 1.5 m: KGoal found
  } lines;
};

/// [non-rt] Run the evaluation. Errors: the simulator or camera files could not be loaded.
Result<Report> run(const Options& opt);
/// [non-rt] The report as a table for people.
std::string to_table(const Report& r);
/// [non-rt] The report as JSON.
std::string to_json(const Report& r);

}  // namespace reflex::vision::eval
