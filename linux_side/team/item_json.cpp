// item_to_json implementation; see item_json.hpp.
#include "linux_side/team/item_json.hpp"

#include <cstring>
#include <utility>
#include <string>

#include "linux_side/rtdb/include/reflex_items.h"

namespace reflex::team {
namespace {
using nlohmann::json;

template <class T>
bool load(std::span<const std::byte> b, T& out) {
  if (b.size() != sizeof(T)) return false;
  std::memcpy(&out, b.data(), sizeof(T));
  return true;
}
std::string text(const char* s, std::size_t cap) { return std::string(s, strnlen(s, cap)); }

json ball(const ReflexBall& b) {
  return {{"frame_seq", b.frame_seq}, {"found", b.found != 0}, {"camera", b.camera}, {"image_x", b.image_x},
          {"image_y", b.image_y}, {"radius_px", b.radius_px}, {"ground_x", b.ground_x}, {"ground_y", b.ground_y},
          {"distance_m", b.distance_m}, {"confidence", b.confidence}};
}
json obstacles(const ReflexObstacles& o) {
  json near = json::array();
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(o.sector_count, REFLEX_OBSTACLE_SECTORS); ++i)
    near.push_back(o.nearest_m[i] > 0 ? json(o.nearest_m[i]) : json(nullptr));
  return {{"frame_seq", o.frame_seq}, {"camera", o.camera}, {"first_sector_rad", o.first_sector_rad},
          {"sector_width_rad", o.sector_width_rad}, {"nearest_m", std::move(near)}};
}
json health(const ReflexVisionHealth& h) {
  static const char* const kCamStates[] = {"off", "streaming", "lost", "ended"};
  static const char* const kTaskStates[] = {"starting", "running", "restarting", "dead", "stalled"};
  static const std::pair<std::uint32_t, const char*> kDegraded[] = {
      {REFLEX_DEGRADED_HARD_MISS, "hard_miss"},     {REFLEX_DEGRADED_EXEC_STALLED, "exec_stalled"},
      {REFLEX_DEGRADED_TRACKER_DEAD, "tracker_dead"}, {REFLEX_DEGRADED_RTDB_WRITES, "rtdb_writes"},
      {REFLEX_DEGRADED_CAMERA, "camera"},           {REFLEX_DEGRADED_TRACE, "trace"}};
  json tasks = json::array(), cams = json::array(), degraded = json::array();
  for (std::uint32_t t = 0; t < std::min<std::uint32_t>(h.task_count, REFLEX_MAX_VISION_TASKS); ++t) {
    const auto& x = h.tasks[t];
    tasks.push_back({{"name", text(x.name, sizeof x.name)}, {"hard", x.hard != 0},
                     {"state", x.state < 5 ? kTaskStates[x.state] : "?"}, {"activations", x.activations},
                     {"overruns", x.overruns}, {"skipped_frames", x.skipped_frames}, {"deadline_misses", x.deadline_misses},
                     {"watchdog", x.watchdog}, {"restarts", x.restarts}, {"max_interval_ms", x.max_interval_us / 1000.0},
                     {"last_response_ms", x.last_response_us / 1000.0}, {"worst_response_ms", x.worst_response_us / 1000.0}});
  }
  for (const auto& [bit, name] : kDegraded)
    if (h.degraded & bit) degraded.push_back(name);
  for (std::uint32_t c = 0; c < std::min<std::uint32_t>(h.camera_count, REFLEX_MAX_VISION_CAMERAS); ++c) {
    const auto& x = h.cameras[c];
    cams.push_back({{"name", text(x.name, sizeof x.name)}, {"state", x.state < 4 ? kCamStates[x.state] : "?"},
                    {"frames", x.frames}, {"dropped", x.dropped}, {"lost", x.lost}, {"source_errors", x.source_errors}});
  }
  return {{"frame_seq", h.frame_seq}, {"degraded", std::move(degraded)}, {"hard_misses", h.hard_misses},
          {"exec_stalls", h.exec_stalls}, {"tasks", std::move(tasks)}, {"cameras", std::move(cams)}};
}
json pose(const ReflexPose& p) {
  static const char* const kSources[] = {"none", "localisation", "sim_truth"};
  return {{"frame_seq", p.frame_seq}, {"x", p.x}, {"y", p.y}, {"heading_rad", p.heading_rad}, {"confidence", p.confidence},
          {"source", p.source >= 0 && p.source < 3 ? kSources[p.source] : "?"}};
}
json world_ball(const ReflexWorldBall& w) {
  return {{"frame_seq", w.frame_seq}, {"found", w.found != 0}, {"camera", w.camera}, {"x", w.x}, {"y", w.y},
          {"confidence", w.confidence}, {"age_ms", w.age_ms}};
}
json world_obstacles(const ReflexWorldObstacles& w) {
  json list = json::array();
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(w.count, REFLEX_MAX_WORLD_OBSTACLES); ++i)
    list.push_back({{"x", w.obstacles[i].x}, {"y", w.obstacles[i].y}, {"width_m", w.obstacles[i].width_m}, {"camera", w.obstacles[i].camera}});
  return {{"frame_seq", w.frame_seq}, {"age_ms", w.age_ms}, {"obstacles", std::move(list)}};
}
json truth(const ReflexSimTruth& t) {
  json robots = json::array();
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(t.robot_count, REFLEX_MAX_TRUTH_ROBOTS); ++i)
    robots.push_back({{"x", t.robots_xy[i][0]}, {"y", t.robots_xy[i][1]}});
  return {{"frame_seq", t.frame_seq}, {"robot", {{"x", t.robot_x}, {"y", t.robot_y}, {"heading_rad", t.robot_heading_rad}}},
          {"ball", {{"x", t.ball_x}, {"y", t.ball_y}}}, {"robots", std::move(robots)}};
}
}  // namespace

json item_to_json(std::string_view name, std::span<const std::byte> b) {
  if (name == "BALL_FR" || name == "BALL_OM") {
    ReflexBall v;
    return load(b, v) ? ball(v) : json(nullptr);
  }
  if (name == "OBSTACLES_FR" || name == "OBSTACLES_OM") {
    ReflexObstacles v;
    return load(b, v) ? obstacles(v) : json(nullptr);
  }
  if (name == "VISION_HEALTH") {
    ReflexVisionHealth v;
    return load(b, v) ? health(v) : json(nullptr);
  }
  if (name == "POSE") {
    ReflexPose v;
    return load(b, v) ? pose(v) : json(nullptr);
  }
  if (name == "WORLD_BALL") {
    ReflexWorldBall v;
    return load(b, v) ? world_ball(v) : json(nullptr);
  }
  if (name == "WORLD_OBSTACLES") {
    ReflexWorldObstacles v;
    return load(b, v) ? world_obstacles(v) : json(nullptr);
  }
  if (name == "SIM_TRUTH") {
    ReflexSimTruth v;
    return load(b, v) ? truth(v) : json(nullptr);
  }
  if (name == "GAME_STATE") {
    std::int32_t v;
    return load(b, v) ? json(v) : json(nullptr);
  }
  return nullptr;
}

}  // namespace reflex::team
