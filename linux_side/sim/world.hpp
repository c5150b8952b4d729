// The synthetic world's state and motion: our robot (alternating between a patrol path around
// the field and chasing the ball, which it then kicks away), the ball (friction, bounces, random
// kicks) and the other robots (random waypoints). Deterministic: one std::mt19937_64 seeded from
// the config drives every random choice; step() never allocates.
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include "linux_side/sim/config.hpp"
#include "linux_side/sim/truth.hpp"
#include "shared/clock.hpp"

namespace reflex::sim {

struct Disc {
  double x = 0, y = 0, vx = 0, vy = 0;
  double tx = 0, ty = 0;  // waypoint (other robots)
};

/// Static objects of the field: goals (boxes) and corner posts (cylinders), field frame.
struct Box {
  double x0, y0, z0, x1, y1, z1;
};
struct Post {
  double x, y;
  bool blue;
  int id;
};

class World {
 public:
  /// [init-only] Specs must be valid (see validate()).
  World(const SimSpec& sim, const FieldSpec& field);

  /// [rt-safe] Advance by dt (sub-steps of at most 10 ms).
  void step(Duration dt) noexcept;

  const SimSpec& sim() const noexcept { return sim_; }
  const FieldSpec& field() const noexcept { return field_; }
  std::uint64_t frame() const noexcept { return frame_; }
  Duration time() const noexcept { return time_; }
  const RobotPose& robot() const noexcept { return robot_; }
  const Disc& ball() const noexcept { return ball_; }
  /// The ball's orientation (body -> field rotation, row-major 3x3): it rolls without slipping, so
  /// its texture turns as it moves.
  const std::array<double, 9>& ball_rotation() const noexcept { return ball_rot_; }
  int robot_count() const noexcept { return sim_.robots; }
  const Disc& other(int i) const noexcept { return others_[static_cast<std::size_t>(i)]; }
  const Box& goal(bool blue) const noexcept { return blue ? blue_goal_ : yellow_goal_; }
  const std::array<Post, 4>& posts() const noexcept { return posts_; }
  /// Goal mouth centre (on the goal line), field frame.
  double goal_line_x(bool blue) const noexcept;

  /// [rt-safe] Fill the world part of the truth (objects relative to the robot); camera parts are
  /// left as they are.
  void fill_truth(FrameTruth& t) const noexcept;

 private:
  double uniform(double a, double b) noexcept;
  void substep(double dt) noexcept;
  void step_own_robot(double dt) noexcept;
  void step_other_robots(double dt) noexcept;
  void step_ball(double dt) noexcept;
  void kick(double dir_rad) noexcept;
  void roll_ball(double dx, double dy) noexcept;

  SimSpec sim_;
  FieldSpec field_;
  std::mt19937_64 rng_;
  std::uint64_t frame_ = 0;
  Duration time_{};
  RobotPose robot_;
  Disc ball_;
  std::array<double, 9> ball_rot_{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<Disc, kMaxRobots> others_{};
  Box blue_goal_{}, yellow_goal_{};
  std::array<Post, 4> posts_{};
  // Behaviour of our robot.
  bool chasing_ = false;
  double mode_left_s_ = 0;
  int waypoint_ = 0;
  double kick_timer_s_ = 0;
  double look_phase_ = 0;
};

}  // namespace reflex::sim
