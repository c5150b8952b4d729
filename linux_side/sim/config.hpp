// Configuration of the synthetic field world: the field's layout (config/field.yaml) and the
// simulation itself (config/sim.yaml: seed, moving objects, camera effects). Loaders check every
// value and name file, line and key of the first bad one.
#pragma once

#include <cstdint>
#include <string>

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

struct EffectsSpec {
  double noise_sigma = 0.0;            // grey levels, per channel
  double illumination_gradient = 0.0;  // relative brightness change across the image
  double vignetting = 0.0;             // relative darkening at the corners
  bool motion_blur = false;            // horizontal blur from the robot's turn rate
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
