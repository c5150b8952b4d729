// World state composition; see world_state.hpp.
#include "linux_side/team/world_state.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::team {
namespace {
template <class T>
std::optional<rtdb::Sample<T>> read(const rtdb::Rtdb& db, int id) noexcept {
  if (id < 0) return std::nullopt;
  auto r = db.get<T>(db.self(), id);
  if (!r) return std::nullopt;
  return *r;
}

std::uint32_t ms32(Duration d) {
  return static_cast<std::uint32_t>(std::clamp<std::int64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(d).count(), 0, UINT32_MAX));
}

// Cluster one camera's sectors into obstacles (robot frame -> field), appending to `out`.
// An OBSTACLES item is used only if its geometry is sane: sectors within one turn, distances
// within kMaxRange (a garbled item must not put a wall across the field).
constexpr float kMaxRange = 25.0f;  // m: beyond the field's diagonal
bool sane(const ReflexObstacles& o) {
  const auto n = static_cast<float>(std::min<std::uint32_t>(o.sector_count, REFLEX_OBSTACLE_SECTORS));
  return o.sector_width_rad > 0 && o.sector_width_rad * n <= 2 * static_cast<float>(M_PI) + 1e-3f && std::isfinite(o.first_sector_rad);
}

void cluster(const ReflexPose& pose, const ReflexObstacles& o, float join_m, ReflexWorldObstacle* out, std::uint32_t& n,
             std::uint32_t cap, float* dist) {
  if (!sane(o)) return;
  const std::uint32_t sectors = std::min<std::uint32_t>(o.sector_count, REFLEX_OBSTACLE_SECTORS);
  auto present = [&](std::uint32_t s) { return o.nearest_m[s] > 0 && o.nearest_m[s] <= kMaxRange; };
  std::uint32_t s = 0;
  while (s < sectors) {
    if (!present(s)) {  // REFLEX_OBSTACLE_NONE (or NaN, or out of range): free sector
      ++s;
      continue;
    }
    std::uint32_t e = s + 1;
    float nearest = o.nearest_m[s];
    std::uint32_t at = s;
    while (e < sectors && present(e) && std::fabs(o.nearest_m[e] - o.nearest_m[e - 1]) < join_m) {
      if (o.nearest_m[e] < nearest) {
        nearest = o.nearest_m[e];
        at = e;
      }
      ++e;
    }
    const float angle = o.first_sector_rad + (static_cast<float>(at) + 0.5f) * o.sector_width_rad;
    const FieldPoint p = to_field(pose, nearest * std::cos(angle), nearest * std::sin(angle));
    const float width = nearest * o.sector_width_rad * static_cast<float>(e - s);
    // Keep the nearest `cap`: replace the farthest kept one when full.
    std::uint32_t slot = n;
    if (n == cap) {
      slot = static_cast<std::uint32_t>(std::max_element(dist, dist + n) - dist);
      if (dist[slot] <= nearest) slot = cap;
    } else {
      ++n;
    }
    if (slot < cap) {
      out[slot] = {p.x, p.y, width, o.camera};
      dist[slot] = nearest;
    }
    s = e;
  }
}
}  // namespace

FieldPoint to_field(const ReflexPose& pose, float rx, float ry) noexcept {
  const float c = std::cos(pose.heading_rad), s = std::sin(pose.heading_rad);
  return {pose.x + c * rx - s * ry, pose.y + s * rx + c * ry};
}

ReflexWorldBall compose_ball(const ReflexPose& pose, BallSighting front, BallSighting omni, Duration max_age) noexcept {
  ReflexWorldBall w{};
  const BallSighting* best = nullptr;
  for (const BallSighting* s : {&front, &omni}) {
    if (!s->ball || !s->ball->found || s->age > max_age) continue;
    if (!best || s->age < best->age || (s->age == best->age && s->ball->confidence > best->ball->confidence)) best = s;
  }
  if (!best) return w;
  const FieldPoint p = to_field(pose, best->ball->ground_x, best->ball->ground_y);
  w.frame_seq = best->ball->frame_seq;
  w.found = 1;
  w.camera = best->ball->camera;
  w.x = p.x;
  w.y = p.y;
  w.confidence = best->ball->confidence;
  w.age_ms = ms32(best->age);
  return w;
}

ReflexWorldObstacles compose_obstacles(const ReflexPose& pose, const ReflexObstacles* front, const ReflexObstacles* omni,
                                       Duration age, float join_m) noexcept {
  ReflexWorldObstacles w{};
  float dist[REFLEX_MAX_WORLD_OBSTACLES] = {};
  std::uint32_t n = 0;
  for (const ReflexObstacles* o : {front, omni}) {
    if (!o) continue;
    w.frame_seq = std::max(w.frame_seq, o->frame_seq);
    cluster(pose, *o, join_m, w.obstacles, n, REFLEX_MAX_WORLD_OBSTACLES, dist);
  }
  // Nearest first (insertion sort: at most 16 entries).
  for (std::uint32_t i = 1; i < n; ++i)
    for (std::uint32_t j = i; j > 0 && dist[j] < dist[j - 1]; --j) {
      std::swap(dist[j], dist[j - 1]);
      std::swap(w.obstacles[j], w.obstacles[j - 1]);
    }
  w.count = n;
  w.age_ms = ms32(age);
  return w;
}

std::optional<WorldComposer> WorldComposer::create(rtdb::Rtdb& db) {
  WorldComposer c(db);
  const int self = db.self();
  auto id = [&](const char* name, std::size_t size) {
    const int i = db.item_id(name);
    return i >= 0 && db.item_size(self, i) == size ? i : -1;
  };
  c.world_ball_ = id("WORLD_BALL", sizeof(ReflexWorldBall));
  c.world_obs_ = id("WORLD_OBSTACLES", sizeof(ReflexWorldObstacles));
  if (c.world_ball_ < 0 && c.world_obs_ < 0) return std::nullopt;
  c.pose_ = id("POSE", sizeof(ReflexPose));
  c.ball_fr_ = id("BALL_FR", sizeof(ReflexBall));
  c.ball_om_ = id("BALL_OM", sizeof(ReflexBall));
  c.obs_fr_ = id("OBSTACLES_FR", sizeof(ReflexObstacles));
  c.obs_om_ = id("OBSTACLES_OM", sizeof(ReflexObstacles));
  return c;
}

void WorldComposer::update() noexcept {
  const auto pose = read<ReflexPose>(*db_, pose_);
  if (!pose || pose->value.source == REFLEX_POSE_NONE) {
    ++no_pose_;
    return;
  }
  if (world_ball_ >= 0) {
    const auto fr = read<ReflexBall>(*db_, ball_fr_);
    const auto om = read<ReflexBall>(*db_, ball_om_);
    const BallSighting f{fr ? &fr->value : nullptr, fr ? fr->age : Duration{}};
    const BallSighting o{om ? &om->value : nullptr, om ? om->age : Duration{}};
    const auto w = compose_ball(pose->value, f, o, std::chrono::seconds(1));
    if (db_->put(world_ball_, w)) ++written_;
  }
  if (world_obs_ >= 0) {
    const auto fr = read<ReflexObstacles>(*db_, obs_fr_);
    const auto om = read<ReflexObstacles>(*db_, obs_om_);
    const Duration age = std::max(fr ? fr->age : Duration{}, om ? om->age : Duration{});
    const auto w = compose_obstacles(pose->value, fr ? &fr->value : nullptr, om ? &om->value : nullptr, age);
    if (db_->put(world_obs_, w)) ++written_;
  }
}

}  // namespace reflex::team
