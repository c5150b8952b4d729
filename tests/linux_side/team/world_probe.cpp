// team-world-probe: writes a robot's world-state inputs into its RTDB once, for the web and MCAP
// tests (what the pipeline and the synthetic field write on a real robot):
//   team-world-probe --conf C --agent robot1 --region R [--pose X,Y,HEADING] [--ball-fr GX,GY,CONF]
//                    [--obstacle-om ANGLE_RAD,DIST_M] [--truth RX,RY,RH,BX,BY] [--health TASKS]
//                    [--fill BYTE] [--every-ms 50 --for-s 60]
// --ball-fr is in the robot frame (x forward, y left), like the Ball_Fr tracker writes it; the
// bridge's world composer turns it into WORLD_BALL in field coordinates. --fill writes every other
// shared item as that byte (e.g. 0x42), so every item has a value. With --every-ms it keeps
// rewriting them (a tracker's fresh results) until --for-s has passed or SIGTERM.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <thread>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/rtdb.hpp"

using namespace reflex;

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

std::vector<float> floats(const std::string& s) {
  std::vector<float> v;
  std::stringstream in(s);
  for (std::string x; std::getline(in, x, ',');) v.push_back(std::stof(x));
  return v;
}
template <class T>
bool put(rtdb::Rtdb& db, const char* name, const T& v) {
  const int id = db.item_id(name);
  if (id < 0 || db.item_size(db.self(), id) != sizeof(T)) return std::fprintf(stderr, "no item %s of that size\n", name), false;
  if (!db.put(id, v)) return std::fprintf(stderr, "put %s failed\n", name), false;
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"team-world-probe: write world-state inputs into an RTDB"};
  std::string conf, agent, region, pose, ball, obstacle, truth;
  int health = 0, fill = -1, every_ms = 0;
  double for_s = 60;
  app.add_option("--conf", conf)->required();
  app.add_option("--agent", agent)->required();
  app.add_option("--region", region)->required();
  app.add_option("--pose", pose, "X,Y,HEADING (field frame)");
  app.add_option("--ball-fr", ball, "GX,GY,CONF (robot frame)");
  app.add_option("--obstacle-om", obstacle, "ANGLE_RAD,DIST_M (robot frame)");
  app.add_option("--truth", truth, "RX,RY,RH,BX,BY (field frame)");
  app.add_option("--health", health, "VISION_HEALTH with this many tasks");
  app.add_option("--fill", fill, "every other shared item: this byte");
  app.add_option("--every-ms", every_ms, "rewrite every this many ms (0: once)");
  app.add_option("--for-s", for_s, "with --every-ms: stop after this long");
  CLI11_PARSE(app, argc, argv);
  rtdb::OpenOptions o;
  o.config_path = conf;
  o.agent = agent;
  o.region_name = region;
  auto db = rtdb::Rtdb::open(o);
  if (!db) return std::fprintf(stderr, "%s\n", db.error().message.c_str()), 1;
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(for_s);
  bool ok = true;
  // Items this run writes with values of its own are not filled (a reader must never see the fill
  // between the two writes).
  const auto given = [&](const std::string& n) {
    return (n == "POSE" && !pose.empty()) || ((n == "BALL_FR" || n == "BALL_OM") && !ball.empty()) ||
           (n == "OBSTACLES_OM" && !obstacle.empty()) || (n == "SIM_TRUTH" && !truth.empty()) ||
           (n == "VISION_HEALTH" && health > 0);
  };
  do {
  if (fill >= 0)
    for (const auto& it : db->items(db->self()))
      if (it.shared && it.name.rfind("WORLD_", 0) != 0 && !given(it.name)) {
        std::vector<std::byte> b(it.size, std::byte{static_cast<unsigned char>(fill)});
        ok &= db->put_raw(it.id, b).has_value();
      }
  if (!pose.empty()) {
    const auto p = floats(pose);
    ReflexPose v{};
    v.x = p.at(0);
    v.y = p.at(1);
    v.heading_rad = p.at(2);
    v.confidence = 0.9f;
    v.source = REFLEX_POSE_SIM_TRUTH;
    ok &= put(*db, "POSE", v);
  }
  if (!ball.empty()) {
    const auto p = floats(ball);
    ReflexBall v{};
    v.found = 1;
    v.camera = REFLEX_CAMERA_FRONT;
    v.ground_x = p.at(0);
    v.ground_y = p.at(1);
    v.distance_m = std::hypot(v.ground_x, v.ground_y);
    v.confidence = p.at(2);
    ok &= put(*db, "BALL_FR", v);
    ReflexBall none{};
    none.camera = REFLEX_CAMERA_OMNI;
    ok &= put(*db, "BALL_OM", none);
  }
  if (!obstacle.empty()) {
    const auto p = floats(obstacle);
    ReflexObstacles v{};
    v.camera = REFLEX_CAMERA_OMNI;
    v.sector_count = REFLEX_OBSTACLE_SECTORS;
    v.sector_width_rad = static_cast<float>(2 * M_PI / REFLEX_OBSTACLE_SECTORS);
    v.first_sector_rad = static_cast<float>(-M_PI);
    for (auto& d : v.nearest_m) d = REFLEX_OBSTACLE_NONE;
    const int s = static_cast<int>(std::floor((p.at(0) - v.first_sector_rad) / v.sector_width_rad)) % REFLEX_OBSTACLE_SECTORS;
    v.nearest_m[s] = p.at(1);
    ok &= put(*db, "OBSTACLES_OM", v);
  }
  if (!truth.empty()) {
    const auto p = floats(truth);
    ReflexSimTruth v{};
    v.robot_x = p.at(0);
    v.robot_y = p.at(1);
    v.robot_heading_rad = p.at(2);
    v.ball_x = p.at(3);
    v.ball_y = p.at(4);
    ok &= put(*db, "SIM_TRUTH", v);
  }
  if (health > 0) {
    ReflexVisionHealth h{};
    const char* names[] = {"Avoid_Fr", "Avoid_Om", "Ball_Om", "Ball_Fr", "KGoal", "Line"};
    h.task_count = static_cast<std::uint32_t>(std::min(health, 6));
    h.frame_seq = 1200;
    for (unsigned t = 0; t < h.task_count; ++t) {
      std::snprintf(h.tasks[t].name, sizeof h.tasks[t].name, "%s", names[t]);
      h.tasks[t].activations = 1200;
      h.tasks[t].max_interval_us = 53000;
      h.tasks[t].last_response_us = 4000 + 100 * t;
    }
    h.camera_count = 1;
    std::snprintf(h.cameras[0].name, sizeof h.cameras[0].name, "front");
    h.cameras[0].state = REFLEX_CAMSTATE_STREAMING;
    h.cameras[0].frames = 1200;
    ok &= put(*db, "VISION_HEALTH", h);
  }
  if (every_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(every_ms));  // the writer's period
  } while (ok && every_ms > 0 && !g_stop && std::chrono::steady_clock::now() < end);
  return ok ? 0 : 1;
}
