// Configuration of the synthetic field world: the field's layout (config/field.yaml) and the
// simulation itself (config/sim.yaml: seed, moving objects, camera effects). Loaders check every
// value and name file, line and key of the first bad one.
#pragma once

#include <cstdint>
#include <string>

#include "linux_side/capture/colour_range.hpp"
#include "shared/error.hpp"

namespace reflex::sim {

/// RoboCup MSL field, metres. Origin at the centre spot, x towards the yellow goal, y left.
struct FieldSpec {
  double length = 18.0, width = 12.0, line_width = 0.125;
  double centre_circle_radius = 2.0;
  double goal_area_depth = 0.75, goal_area_width = 3.5;
  double penalty_area_depth = 2.25, penalty_area_width = 6.5;
  double corner_arc_radius = 0.75;
  double margin = 1.0;  // carpet beyond the outer lines
  double goal_width = 2.0, goal_height = 1.0, goal_depth = 0.5;
  bool blue_at_negative_x = true;
  double post_radius = 0.0625, post_height = 1.0, post_offset = 0.5;
  double ball_radius = 0.11;
};

using capture::ColourRange;

/// What a real camera adds to the ideal picture. Every effect has a switch (0 / false = off) and a
/// scale (1 = the realistic level config/sim.yaml ships; the evaluator sweeps 0..2).
struct EffectsSpec {
  double noise_sigma = 0.0;            // sensor noise, grey levels per channel (chroma 3/4 of it)
  double chroma_specks = 0.0;          // fraction of pixel pairs with a chroma impulse (demosaicing specks)
  double illumination_gradient = 0.0;  // relative brightness change across the image
  double vignetting = 0.0;             // relative darkening at the corners
  double motion_blur = 0.0;            // scale of the blur from the robot's turn during the exposure (0 = off)
  double exposure_ms = 20.0;           // exposure time the motion blur integrates over
  double exposure = 1.0;               // brightness gain (over 1 saturates highlights)
  double white_balance_shift = 0.0;    // colour cast: red gain 1 + s, blue gain 1 - s (negative: bluish)
  double ball_shading = 0.0;           // 0: flat ball; 1: lit top, shadowed bottom (overhead lights)
  double specular = 0.0;               // highlights on the ball (0 = matte)
  double ball_texture = 0.0;           // seams and logos on the ball (0 = plain)
  double shadows = 0.0;                // soft shadows under robots and the ball
  double carpet_variation = 0.0;       // carpet colour variation and the seams of its rolls
  double self_body = 0.0;              // our own robot in the image: front bumper, omni body and mirror supports
  double clutter = 0.0;                // objects on the hall floor beyond the carpet (bags, shoes, chairs)
  ColourRange colour_range = ColourRange::studio;  // of the frames (linux_side/capture/colour_range.hpp)
};
struct SimSpec {
  std::uint64_t seed = 7;
  std::string field_path = "config/field.yaml";
  std::string front_camera_path = "config/cameras/front.yaml";
  std::string omni_camera_path = "config/cameras/omni.yaml";
  int robots = 5;                      // other robots, 0..kMaxRobots
  double robot_radius = 0.25, robot_height = 0.7;
  double robot_speed = 1.2, other_robot_speed = 0.8;
  double kick_speed_min = 1.5, kick_speed_max = 5.0;
  double ball_friction = 0.4;          // m/s^2
  double kick_interval_min_s = 1.5, kick_interval_max_s = 6.0;
  EffectsSpec effects;
};

/// [non-rt] Read config/field.yaml. Missing keys keep their defaults; bad values are errors
/// ("config/field.yaml:7: field.width: must be > 0").
Result<FieldSpec> load_field(const std::string& path);
/// [non-rt] Read config/sim.yaml (the sim: and effects: sections).
Result<SimSpec> load_sim(const std::string& path);
/// [non-rt] Check a spec built in code (same rules as the loaders).
Result<void> validate(const FieldSpec& f);
Result<void> validate(const SimSpec& s);

}  // namespace reflex::sim
