// World state: the robot's vision results (robot frame: BALL_FR/BALL_OM, OBSTACLES_FR/OM) put into
// field coordinates with its POSE — the WORLD_BALL and WORLD_OBSTACLES items the team and the
// base station share. compose_*() are pure (no allocation, no clock); WorldComposer reads and
// writes the robot's RTDB and is the single producer of the two WORLD items.
#pragma once

#include <cstdint>
#include <optional>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb.hpp"
#include "shared/clock.hpp"

namespace reflex::team {

/// A robot-frame point (x forward, y left) in the field frame of `pose`.
struct FieldPoint {
  float x, y;
};
FieldPoint to_field(const ReflexPose& pose, float rx, float ry) noexcept;

/// One camera's latest ball item and its age.
struct BallSighting {
  const ReflexBall* ball = nullptr;
  Duration age{};
};

/// [rt-safe] The freshest sighting (found, younger than `max_age`; equal ages: the more
/// confident) in field coordinates. Not found when no camera saw it within `max_age`.
ReflexWorldBall compose_ball(const ReflexPose& pose, BallSighting front, BallSighting omni, Duration max_age) noexcept;

/// [rt-safe] Adjacent sectors with an obstacle whose distances differ by less than `join_m` are
/// one obstacle (its nearest point, its width the arc it covers); both cameras' obstacles, nearest
/// first, at most REFLEX_MAX_WORLD_OBSTACLES. `age` is written into the item. An item whose
/// sectors span more than one turn is ignored, and so are distances beyond 25 m.
ReflexWorldObstacles compose_obstacles(const ReflexPose& pose, const ReflexObstacles* front, const ReflexObstacles* omni,
                                       Duration age, float join_m = 0.3f) noexcept;

/// Writes WORLD_BALL and WORLD_OBSTACLES into our own RTDB from POSE and the vision items
/// (reflex-bridge runs it before each burst). Items missing from rtdb.conf make it inert; a robot
/// without a POSE (never written, or source NONE) gets no world items and `no_pose()` counts it.
class WorldComposer {
 public:
  /// [init-only] nullopt when this agent has neither WORLD item (nothing to compose).
  static std::optional<WorldComposer> create(rtdb::Rtdb& db);
  /// [non-rt] Compose and write (allocation-free).
  void update() noexcept;
  std::uint64_t written() const noexcept { return written_; }
  std::uint64_t no_pose() const noexcept { return no_pose_; }

 private:
  explicit WorldComposer(rtdb::Rtdb& db) : db_(&db) {}
  rtdb::Rtdb* db_;
  int pose_ = -1, ball_fr_ = -1, ball_om_ = -1, obs_fr_ = -1, obs_om_ = -1, world_ball_ = -1, world_obs_ = -1;
  std::uint64_t written_ = 0, no_pose_ = 0;
};

}  // namespace reflex::team
