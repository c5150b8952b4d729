// World motion: simple kinematics with bounded acceleration and turn rate; every random choice
// comes from the seeded engine, drawn in a fixed order, so a seed replays exactly.
#include "linux_side/sim/world.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap_angle(double a) noexcept {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

// Patrol path of our robot, as fractions of the half-length and half-width of the field.
constexpr std::array<std::array<double, 2>, 6> kPatrol = {{{-0.6, -0.5}, {0.0, -0.65}, {0.6, -0.5},
                                                           {0.7, 0.3}, {0.0, 0.55}, {-0.7, 0.3}}};

}  // namespace

World::World(const SimSpec& sim, const FieldSpec& field) : sim_(sim), field_(field), rng_(sim.seed) {
  const double hl = field_.length / 2, hw = field_.width / 2;
  const double bx = field_.blue_at_negative_x ? -1.0 : 1.0;
  auto goal_box = [&](double side) {
    const double gx = side * hl;
    const double x0 = side < 0 ? gx - field_.goal_depth : gx;
    const double x1 = side < 0 ? gx : gx + field_.goal_depth;
    return Box{x0, -field_.goal_width / 2, 0.0, x1, field_.goal_width / 2, field_.goal_height};
  };
  blue_goal_ = goal_box(bx);
  yellow_goal_ = goal_box(-bx);
  const double px = hl + field_.post_offset, py = hw + field_.post_offset;
  posts_ = {Post{bx * px, py, true, 0}, Post{bx * px, -py, true, 1}, Post{-bx * px, py, false, 0},
            Post{-bx * px, -py, false, 1}};

  robot_.x = -0.3 * hl;
  robot_.y = -0.3 * hw;
  robot_.heading_rad = 0;
  ball_.x = uniform(-0.3 * hl, 0.3 * hl);
  ball_.y = uniform(-0.3 * hw, 0.3 * hw);
  for (int i = 0; i < sim_.robots; ++i) {
    auto& o = others_[static_cast<std::size_t>(i)];
    do {
      o.x = uniform(-hl + 1, hl - 1);
      o.y = uniform(-hw + 1, hw - 1);
    } while (std::hypot(o.x - robot_.x, o.y - robot_.y) < 1.5);
    o.tx = uniform(-hl + 1, hl - 1);
    o.ty = uniform(-hw + 1, hw - 1);
  }
  mode_left_s_ = uniform(2.0, 5.0);
  kick_timer_s_ = uniform(sim_.kick_interval_min_s, sim_.kick_interval_max_s);
}

double World::uniform(double a, double b) noexcept {
  // 53 random bits -> [0, 1): the same on every platform (std distributions are not).
  const double u = static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
  return a + (b - a) * u;
}

double World::goal_line_x(bool blue) const noexcept {
  const double s = (blue == field_.blue_at_negative_x) ? -1.0 : 1.0;
  return s * field_.length / 2;
}

void World::kick(double dir_rad) noexcept {
  const double v = uniform(sim_.kick_speed_min, sim_.kick_speed_max);
  ball_.vx = v * std::cos(dir_rad);
  ball_.vy = v * std::sin(dir_rad);
}

void World::roll_ball(double dx, double dy) noexcept {
  // Rolling by (dx, dy) turns the ball by |d| / r about the horizontal axis up x d (Rodrigues).
  const double d = std::hypot(dx, dy);
  if (d < 1e-12) return;
  const double ang = d / field_.ball_radius, kx = -dy / d, ky = dx / d;  // axis (kx, ky, 0)
  const double c = std::cos(ang), s = std::sin(ang), t = 1 - c;
  const double m[9] = {t * kx * kx + c, t * kx * ky, s * ky, t * kx * ky, t * ky * ky + c, -s * kx, -s * ky, s * kx, c};
  std::array<double, 9> r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) r[static_cast<std::size_t>(3 * i + j)] += m[3 * i + k] * ball_rot_[static_cast<std::size_t>(3 * k + j)];
  // Re-orthonormalise the rows (Gram-Schmidt) so rounding never accumulates.
  auto row = [&](int i) { return &r[static_cast<std::size_t>(3 * i)]; };
  auto normalise = [](double* v) {
    const double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) v[k] /= l;
  };
  normalise(row(0));
  const double d01 = row(0)[0] * row(1)[0] + row(0)[1] * row(1)[1] + row(0)[2] * row(1)[2];
  for (int k = 0; k < 3; ++k) row(1)[k] -= d01 * row(0)[k];
  normalise(row(1));
  const double* a = row(0);
  const double* b = row(1);
  double* z = row(2);
  z[0] = a[1] * b[2] - a[2] * b[1];
  z[1] = a[2] * b[0] - a[0] * b[2];
  z[2] = a[0] * b[1] - a[1] * b[0];
  ball_rot_ = r;
}

void World::step(Duration dt) noexcept {
  double left = std::chrono::duration<double>(dt).count();
  while (left > 1e-9) {
    const double h = std::min(left, 0.01);
    substep(h);
    left -= h;
  }
  time_ += dt;
  ++frame_;
}

void World::substep(double dt) noexcept {
  step_own_robot(dt);
  step_other_robots(dt);
  step_ball(dt);
}

// Our robot: patrol <-> chase, looking around while it patrols; kicks the ball it reaches.
void World::step_own_robot(double dt) noexcept {
  const double hl = field_.length / 2, hw = field_.width / 2;
  const double wall_x = hl + field_.margin, wall_y = hw + field_.margin;
  const double R = sim_.robot_radius, r = field_.ball_radius;
  mode_left_s_ -= dt;
  if (mode_left_s_ <= 0) {
    chasing_ = !chasing_;
    mode_left_s_ = chasing_ ? uniform(4.0, 10.0) : uniform(3.0, 8.0);
  }
  double tx, ty;
  if (chasing_) {
    tx = ball_.x;
    ty = ball_.y;
  } else {
    tx = kPatrol[static_cast<std::size_t>(waypoint_)][0] * hl;
    ty = kPatrol[static_cast<std::size_t>(waypoint_)][1] * hw;
    if (std::hypot(tx - robot_.x, ty - robot_.y) < 0.5) waypoint_ = (waypoint_ + 1) % static_cast<int>(kPatrol.size());
  }
  const double dx = tx - robot_.x, dy = ty - robot_.y, d = std::hypot(dx, dy);
  const double speed = chasing_ ? std::min(sim_.robot_speed, 0.3 + d) : sim_.robot_speed;
  const double wvx = d > 1e-6 ? speed * dx / d : 0, wvy = d > 1e-6 ? speed * dy / d : 0;
  const double acc = 2.0 * dt;  // m/s^2
  auto approach = [acc](double v, double w) { return v + std::clamp(w - v, -acc, acc); };
  robot_.vx = approach(robot_.vx, wvx);
  robot_.vy = approach(robot_.vy, wvy);
  robot_.x = std::clamp(robot_.x + robot_.vx * dt, -wall_x + R, wall_x - R);
  robot_.y = std::clamp(robot_.y + robot_.vy * dt, -wall_y + R, wall_y - R);
  look_phase_ += dt * 2 * kPi / 7.0;
  double want;
  if (chasing_) {
    want = std::atan2(ball_.y - robot_.y, ball_.x - robot_.x);
  } else {
    const double course = std::hypot(robot_.vx, robot_.vy) > 0.05 ? std::atan2(robot_.vy, robot_.vx) : robot_.heading_rad;
    want = course + 1.0 * std::sin(look_phase_);
  }
  const double turn = std::clamp(wrap_angle(want - robot_.heading_rad), -2.5 * dt, 2.5 * dt);
  robot_.yaw_rate = turn / dt;
  robot_.heading_rad = wrap_angle(robot_.heading_rad + turn);
  if (chasing_ && std::hypot(ball_.x - robot_.x, ball_.y - robot_.y) < R + r + 0.08) {
    kick(robot_.heading_rad + uniform(-2.0, 2.0));
    chasing_ = false;
    mode_left_s_ = uniform(3.0, 8.0);
  }
}

// Other robots: random waypoints, kept apart from us.
void World::step_other_robots(double dt) noexcept {
  const double hl = field_.length / 2, hw = field_.width / 2;
  const double R = sim_.robot_radius;
  for (int i = 0; i < sim_.robots; ++i) {
    auto& o = others_[static_cast<std::size_t>(i)];
    const double ox = o.tx - o.x, oy = o.ty - o.y, od = std::hypot(ox, oy);
    if (od < 0.3) {
      o.tx = uniform(-hl + 1, hl - 1);
      o.ty = uniform(-hw + 1, hw - 1);
    } else {
      o.vx = sim_.other_robot_speed * ox / od;
      o.vy = sim_.other_robot_speed * oy / od;
    }
    o.x += o.vx * dt;
    o.y += o.vy * dt;
    const double sx = o.x - robot_.x, sy = o.y - robot_.y, sd = std::hypot(sx, sy);
    if (sd < 2 * R + 0.1 && sd > 1e-6) {
      o.x = robot_.x + sx / sd * (2 * R + 0.1);
      o.y = robot_.y + sy / sd * (2 * R + 0.1);
    }
  }
}

// The ball: friction, random kicks, bounces off the carpet's edge and the robots.
void World::step_ball(double dt) noexcept {
  const double wall_x = field_.length / 2 + field_.margin, wall_y = field_.width / 2 + field_.margin;
  const double R = sim_.robot_radius, r = field_.ball_radius;
  const double v = std::hypot(ball_.vx, ball_.vy);
  if (v > 1e-9) {
    const double nv = std::max(0.0, v - sim_.ball_friction * dt);
    ball_.vx *= nv / v;
    ball_.vy *= nv / v;
  }
  kick_timer_s_ -= dt;
  if (kick_timer_s_ <= 0) {
    if (v < 1.0) kick(uniform(-kPi, kPi));
    kick_timer_s_ = uniform(sim_.kick_interval_min_s, sim_.kick_interval_max_s);
  }
  ball_.x += ball_.vx * dt;
  ball_.y += ball_.vy * dt;
  roll_ball(ball_.vx * dt, ball_.vy * dt);
  if (std::abs(ball_.x) > wall_x - r) {
    ball_.x = std::copysign(wall_x - r, ball_.x);
    ball_.vx = -0.6 * ball_.vx;
  }
  if (std::abs(ball_.y) > wall_y - r) {
    ball_.y = std::copysign(wall_y - r, ball_.y);
    ball_.vy = -0.6 * ball_.vy;
  }
  auto bounce = [&](double cx, double cy) {
    const double bx = ball_.x - cx, by = ball_.y - cy, bd = std::hypot(bx, by);
    if (bd >= R + r || bd < 1e-9) return;
    const double nx = bx / bd, ny = by / bd;
    ball_.x = cx + nx * (R + r);
    ball_.y = cy + ny * (R + r);
    const double vn = ball_.vx * nx + ball_.vy * ny;
    if (vn < 0) {
      ball_.vx -= 1.6 * vn * nx;
      ball_.vy -= 1.6 * vn * ny;
    }
  };
  for (int i = 0; i < sim_.robots; ++i) bounce(others_[static_cast<std::size_t>(i)].x, others_[static_cast<std::size_t>(i)].y);
  bounce(robot_.x, robot_.y);
}

void World::fill_truth(FrameTruth& t) const noexcept {
  t.frame = frame_;
  t.sim_time = time_;
  t.robot = robot_;
  const double c = std::cos(robot_.heading_rad), s = std::sin(robot_.heading_rad);
  int n = 0;
  auto add = [&](ObjectKind kind, int id, double wx, double wy, double z, double radius) -> ObjectTruth& {
    ObjectTruth& o = t.objects[static_cast<std::size_t>(n++)];
    o.kind = kind;
    o.id = id;
    o.world_x = wx;
    o.world_y = wy;
    const double dx = wx - robot_.x, dy = wy - robot_.y;
    o.x_m = c * dx + s * dy;
    o.y_m = -s * dx + c * dy;
    o.z_m = z;
    o.distance_m = std::hypot(o.x_m, o.y_m);
    o.bearing_rad = std::atan2(o.y_m, o.x_m);
    o.radius_m = radius;
    o.nearest_m = std::max(0.0, o.distance_m - radius);
    return o;
  };
  add(ObjectKind::ball, 0, ball_.x, ball_.y, field_.ball_radius, field_.ball_radius);
  for (bool blue : {true, false}) {
    const double gx = goal_line_x(blue);
    ObjectTruth& o = add(blue ? ObjectKind::blue_goal : ObjectKind::yellow_goal, 0, gx, 0.0, field_.goal_height / 2,
                         field_.goal_width / 2);
    // Nearest point of the goal mouth segment.
    const double ny = std::clamp(robot_.y, -field_.goal_width / 2, field_.goal_width / 2);
    o.nearest_m = std::hypot(gx - robot_.x, ny - robot_.y);
  }
  for (const auto& p : posts_)
    add(p.blue ? ObjectKind::blue_post : ObjectKind::yellow_post, p.id, p.x, p.y, field_.post_height / 2, field_.post_radius);
  for (int i = 0; i < sim_.robots; ++i)
    add(ObjectKind::robot, i, others_[static_cast<std::size_t>(i)].x, others_[static_cast<std::size_t>(i)].y,
        sim_.robot_height / 2, sim_.robot_radius);
  t.object_count = n;
}

}  // namespace reflex::sim
