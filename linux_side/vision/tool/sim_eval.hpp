// Vision against the synthetic field's ground truth. It scores the robot's own code path: the
// pipeline's VisionAssets (colour tables, the one ground model, scan geometry, self masks, from
// config/robot.yaml and the camera files) and one tasks::TaskRunner (rt/tasks) per process of the robot's
// process table, fed the simulator's frames — not a copy of the trackers' wiring. Next to it, a
// naive OpenCV ball detector (HSV threshold + largest blob) on the same frames. A detection counts
// as found only on the ball (within its image radius of the true centre); elsewhere it is a false
// positive. A sweep runs
// the camera effects and noise levels one by one at 320x240 and 640x480. Used by the ground-truth
// tests and by reflex-vision-eval (which also writes annotated PNGs). [non-rt]
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "linux_side/sim/config.hpp"
#include "shared/error.hpp"

namespace reflex::vision::eval {

struct Options {
  std::string sim_yaml = "config/sim.yaml";
  std::string robot_yaml = "config/robot.yaml";  // cameras, colours, process table: the robot's
  std::string colours;      // override the robot's colour file (empty: the robot's)
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int frames = 500;         // per seed
  int steps_per_frame = 1;  // world steps of period_ms between evaluated frames
  double period_ms = 50;
  int width = 320, height = 240;
  double noise_sigma = -1;  // < 0: keep the sim file's
  std::optional<sim::EffectsSpec> effects;  // replace the sim file's effects
  int robots = -1;          // >= 0: override the number of other robots (0: an empty field)
  bool self_mask = true;    // false: run the obstacle scans without the cameras' self masks
  bool naive = true;        // also run the naive OpenCV detector
  std::string png_dir;      // empty: no PNGs
  int png_every = 100;      // frames between PNGs
  int png_failures = 20;    // PNGs of frames where a visible ball was missed (at most)
  bool progress = false;    // progress line on stderr
  bool show = false;        // live window of the front camera's annotated view, when a display exists
  std::string sweep_rows;   // --sweep: only the rows whose name contains this (empty: all)
};

struct Rate {
  long n = 0, hit = 0;
  double rate() const { return n ? static_cast<double>(hit) / static_cast<double>(n) : 1.0; }
};

/// A ball detector's score on one camera.
struct BallScore {
  Rate found;             // visible frames: a detection on the ball (within its radius r, >= 1.5 px, of its centre)
  Rate found_near, found_mid, found_far;  // the same for balls < 3 m, 3..6 m, > 6 m away
  Rate wrong_place;       // frames with a detection while the ball is (partly) in view: not at the ball
  Rate silent_absent;     // frames without any ball pixel: nothing reported
  Rate ground_ok;         // found, with a ground position: error <= 10% of the distance (reflex only)
  double mean_error_px = 0, max_error_px = 0;  // of the found ones
  double mean_us = 0, max_us = 0;              // CPU time per frame
  double mean_pixels = 0, max_pixels = 0;      // pixels visited (reflex only)
  long budget_hits = 0;                        // frames where the pixel cap cut the search (reflex only)
  // Frame by frame against the naive detector on the same frame (reflex only, with the naive one
  // run): the smallest naive / reflex CPU-time ratio, and the frames where reflex took longer.
  // One CPU-time reading each: a VM stall counted as thread time on our side can flip a frame.
  double slowest_ratio = 0;
  long slower_frames = 0;
  // The typical frame: the median over frames of naive / reflex CPU time, one (first) run each on
  // the frame as it arrives (the robot's case: caches cold after the camera's write). A median,
  // because a stall of the machine spoils a mean in either direction.
  double median_ratio = 0;
};

struct Report {
  long frames = 0;
  int width = 0, height = 0;
  BallScore ball[2];   // reflex: 0 front, 1 omni
  BallScore naive[2];  // the naive OpenCV detector, same frames
  struct Object {
    std::string name;
    Rate found_when_visible;   // visible with >= min_pixels and not cut by the image edge
    Rate silent_when_absent;   // not visible at all
    Rate position_ok;          // found: centre inside the truth's bbox grown by 2 px
  };
  std::vector<Object> objects;  // blue_goal, yellow_goal, blue_post, yellow_post (front)
  struct Obstacles {
    Rate robots_detected;      // robots whose nearest surface is inside the scanned ring/fan
    Rate hits_true;            // sector hits within 0.25 m of a robot, goal or post
    Rate distance_ok;          // detected robots: |sector distance - truth nearest| <= 0.15 m + 10%
    Rate frames_clear;         // frames with no robot, goal or post in range: no sector hit at all
    double false_sectors_per_frame = 0;  // sector hits away from any object, per frame
    std::uint32_t cost_min = 0, cost_max = 0;  // pixel reads per scan
  } obstacles[2];
  struct Lines {
    Rate points_on_lines;      // line points within 0.1 m of a truth line sample
    Rate kind_agrees;          // classified points: straight <-> side/goal/centre/area, curved <-> circle/arc
    long frames_with_lines = 0;
    Rate kgoal_on_goal_line;   // KGoal found: its foot point within 0.15 m of the true goal line
    Rate kgoal_found_near;     // goal line samples seen, goal within 1.5 m: KGoal found
  } lines;
  std::vector<std::string> warnings;  // the robot's asset warnings
};

/// [non-rt] Run the evaluation. Errors: the robot config, the simulator or camera files could not
/// be loaded.
Result<Report> run(const Options& opt);
/// [non-rt] The report as a table for people (80 columns).
std::string to_table(const Report& r);
/// [non-rt] The report as JSON.
std::string to_json(const Report& r);

/// One row of the sweep: an effect configuration at one resolution, reflex next to naive OpenCV.
struct SweepRow {
  std::string name;  // "clean", "shading", ..., "all, noise 16"
  int width = 0, height = 0;
  Report report;
};
/// The sweep's configurations: each effect alone at its realistic level (from the sim file),
/// then all of them with sensor noise 0..16, then all with full-range frames.
std::vector<std::pair<std::string, sim::EffectsSpec>> sweep_configs(const sim::EffectsSpec& realistic);
/// [non-rt] Run every configuration at every size (base options for seeds, frames, files).
Result<std::vector<SweepRow>> run_sweep(const Options& base, const std::vector<std::pair<int, int>>& sizes);
std::string sweep_table(const std::vector<SweepRow>& rows);
/// The obstacle scans' rows of the sweep (robots detected, hits on objects, clear frames).
std::string sweep_obstacle_table(const std::vector<SweepRow>& rows);
std::string sweep_json(const std::vector<SweepRow>& rows);

}  // namespace reflex::vision::eval
