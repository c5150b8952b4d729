// The display process (the paper's debugging display): attaches the newest frame of one camera
// like any reader, draws what the trackers put into the RTDB (ball, obstacles, goals) on it, and
// shows it in an OpenCV window where a display exists ($DISPLAY), or writes a PNG snapshot every
// display.snapshot_every_ms into display.snapshot_dir where none does.
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "linux_side/pipeline/role.hpp"
#include "linux_side/rtdb/include/reflex_items.h"

namespace reflex::pipeline {

int run_display(const RoleArgs& a) {
  const auto& cfg = a.cfg;
  const int cam = cfg.camera_index(a.camera.empty() ? cfg.display.camera : a.camera);
  if (cam < 0) {
    std::fprintf(stderr, "display: unknown camera\n");
    return 2;
  }
  const auto& cc = cfg.cameras[static_cast<std::size_t>(cam)];
  auto ctx = RoleContext::open(a, "display", RoleNeeds{cam, false, true, false});
  if (!ctx) return role_failed("display", ctx.error());
  auto* pool = &(*ctx)->pool();
  const auto reader = (*ctx)->reader();
  auto* db = &(*ctx)->db();
  const bool window = std::getenv("DISPLAY") != nullptr;
  if (!window) {
    std::error_code ec;
    std::filesystem::create_directories(cfg.display.snapshot_dir, ec);
  }
  const bool front = cc.name != "omni";
  const int ball_item = db->item_id(front ? "BALL_FR" : "BALL_OM");
  const int obst_item = db->item_id(front ? "OBSTACLES_FR" : "OBSTACLES_OM");
  auto& h = (*ctx)->shm().header();
  std::uint64_t shots = 0;
  const auto every = window ? std::chrono::milliseconds(100) : cfg.display.snapshot_every;
  while (!g_child_stop.load() && !h.stop.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(every);
    auto f = pool->attach_newest(reader);
    if (!f) continue;
    cv::Mat yuyv(static_cast<int>(f->height), static_cast<int>(f->width), CV_8UC2, const_cast<std::uint8_t*>(f->data),
                 f->stride);
    cv::Mat bgr;
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    const auto seq = f->info.source_sequence;
    (void)pool->detach(reader);
    if (ball_item >= 0) {
      if (auto b = db->get<ReflexBall>(db->self(), ball_item); b && b->value.found) {
        cv::circle(bgr, {int(b->value.image_x), int(b->value.image_y)}, std::max(3, int(b->value.radius_px) + 2),
                   {255, 0, 255}, 2);
        char t[64];
        std::snprintf(t, sizeof t, "ball %.2f m", double(b->value.distance_m));
        cv::putText(bgr, t, {int(b->value.image_x) + 8, int(b->value.image_y)}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 0, 255});
      }
    }
    if (obst_item >= 0) {
      if (auto o = db->get<ReflexObstacles>(db->self(), obst_item); o) {
        int near = 0;
        for (std::uint32_t i = 0; i < o->value.sector_count; ++i) near += o->value.nearest_m[i] >= 0;
        char t[64];
        std::snprintf(t, sizeof t, "obstacle sectors: %d", near);
        cv::putText(bgr, t, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 255});
      }
    }
    char t[64];
    std::snprintf(t, sizeof t, "%s frame %llu", cc.name.c_str(), static_cast<unsigned long long>(seq));
    cv::putText(bgr, t, {4, bgr.rows - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255});
    if (window) {
      cv::imshow("reflex " + cc.name, bgr);
      cv::waitKey(1);
    } else {
      char name[64];
      std::snprintf(name, sizeof name, "/%s-%04llu.png", cc.name.c_str(), static_cast<unsigned long long>(shots++));
      cv::imwrite(cfg.display.snapshot_dir + name, bgr);
    }
  }
  return 0;
}

}  // namespace reflex::pipeline
