// Task work: trackers + cost emulation + RTDB items (see work.hpp).
#include "linux_side/pipeline/work.hpp"

#include "linux_side/pipeline/runtime.hpp"

#include <time.h>

#include <cmath>
#include <cstring>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/vision/ball_detector.hpp"
#include "linux_side/vision/tracker_registry.hpp"

namespace reflex::pipeline {

// ---- assets --------------------------------------------------------------------------------------

Result<std::unique_ptr<VisionAssets>> VisionAssets::load(const RobotConfig& cfg) {
  auto a = std::make_unique<VisionAssets>();
  for (const auto& cam : cfg.cameras) {
    const auto path = cam.calibration.empty() ? "config/cameras/" + cam.name + ".yaml" : cam.calibration;
    auto c = vision::load_camera_assets(cam.name, path, cam.width, cam.height, cfg.colours);
    if (!c) return Unexpected<Error>{c.error()};
    for (auto& w : c->warnings) a->warnings.push_back(std::move(w));
    a->cameras.push_back(std::move(*c));
  }
  return a;
}

// ---- cost model ----------------------------------------------------------------------------------

CostModel::CostModel(const EmulationConfig& e, std::uint64_t stream) noexcept : e_(e), rng_(e.seed * 1000003u + stream) {}

Duration CostModel::cost(std::uint32_t pixels, double scale) noexcept {
  if (!e_.enabled) return Duration::zero();
  double ns = static_cast<double>(e_.per_activation.count()) + e_.ns_per_pixel * static_cast<double>(pixels) * scale;
  if (e_.jitter > 0) {
    std::uniform_real_distribution<double> d(1.0 - e_.jitter, 1.0 + e_.jitter);
    ns *= d(rng_);
  }
  return Duration(static_cast<std::int64_t>(ns));
}

Duration CostModel::thread_cpu() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

void CostModel::spin_cpu_until(Duration cpu_start, Duration cpu) noexcept {
  if (cpu <= Duration::zero()) return;
  const auto target = cpu_start + cpu;
  while (thread_cpu() < target) {
    for (int i = 0; i < 64; ++i) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
  }
}

// ---- runner --------------------------------------------------------------------------------------

std::string item_for_tracker(const std::string& kind) {
  if (kind == "obstacles_front") return "OBSTACLES_FR";
  if (kind == "obstacles_omni") return "OBSTACLES_OM";
  if (kind == "ball_front") return "BALL_FR";
  if (kind == "ball_omni") return "BALL_OM";
  if (kind == "kgoal_omni") return "GOAL_LINES";
  if (kind == "blue_goal") return "GOAL_BLUE";
  if (kind == "yellow_goal") return "GOAL_YELLOW";
  if (kind == "lines_omni") return "FIELD_LINES";
  if (kind == "blue_post") return "POST_BLUE";
  if (kind == "yellow_post") return "POST_YELLOW";
  return "";
}

Result<rtdb::Rtdb> open_rtdb(const RobotConfig& cfg, bool create) {
  rtdb::OpenOptions o;
  o.config_path = cfg.rtdb_conf;
  o.agent = cfg.agent;
  o.region_name = shm_names(cfg).rtdb;
  o.create = create;
  return rtdb::Rtdb::open(o);
}

Result<std::unique_ptr<TaskRunner>> TaskRunner::create(const RobotConfig& cfg, int index, const VisionAssets& assets,
                                                       rtdb::Rtdb* db) {
  const auto& p = cfg.processes[static_cast<std::size_t>(index)];
  std::unique_ptr<TaskRunner> r(new TaskRunner());
  r->name_ = p.name;
  r->kind_ = p.tracker;
  r->camera_ = cfg.camera_index(p.camera);
  r->cost_scale_ = p.cost_scale;
  r->extra_ = p.extra_work;
  const auto& cam = cfg.cameras[static_cast<std::size_t>(r->camera_)];
  vision::TrackerSetup setup;
  setup.width = cam.width;
  setup.height = cam.height;
  const auto& ca = assets.cameras[static_cast<std::size_t>(r->camera_)];
  setup.table = ca.table.get();
  setup.geometry = ca.ground.get();
  setup.scan = ca.vision.has_scan ? &ca.vision.scan : nullptr;
  setup.self_mask = ca.vision.self_mask;
  auto t = vision::make_tracker(p.tracker, setup);
  if (!t) return fail(t.error().code, "process " + p.name + ": " + t.error().message);
  r->tracker_ = std::move(*t);
  r->out_ = std::make_unique<vision::TrackOutput>();
  r->cost_ = std::make_unique<CostModel>(cfg.emulate, static_cast<std::uint64_t>(index) + 1);
  r->db_ = db;
  const auto item = item_for_tracker(p.tracker);
  if (db && !item.empty()) {
    r->item_ = db->item_id(item);
    if (r->item_ < 0)
      return fail(Errc::not_found, "process " + p.name + ": RTDB item " + item + " is not in " +
                                       (cfg.rtdb_conf.empty() ? std::string("the RTDB config") : cfg.rtdb_conf));
  }
  if (p.tracker.rfind("ball", 0) == 0) r->item_kind_ = Item::ball;
  else if (p.tracker.rfind("obstacles", 0) == 0) r->item_kind_ = Item::obstacles;
  else if (p.tracker == "lines_omni" || p.tracker == "kgoal_omni") r->item_kind_ = Item::lines;
  else r->item_kind_ = Item::goal;
  return r;
}

RunResult TaskRunner::run(const FrameRef& f, Duration cpu_start) noexcept {
  RunResult res;
  vision::ImageView view{f.data, f.bytes, static_cast<int>(f.width), static_cast<int>(f.height),
                         static_cast<int>(f.stride), static_cast<vision::PixelFormat>(f.fourcc)};
  vision::FrameInfo info{f.info.source_sequence, f.info.capture_time};
  auto& out = *out_;
  const auto err = tracker_->track(view, info, state_, out);
  res.ok = err == vision::TrackError::ok;
  if (res.ok) state_ = out.state;
  else ++track_errors_;
  res.found = res.ok && (item_kind_ == Item::obstacles ? true : out.object.found);
  if (item_kind_ == Item::lines) res.found = res.ok && out.lines.n_points > 0;
  res.pixels = out.object.pixels_visited;
  res.budget_hit = res.ok && item_kind_ == Item::ball && (out.object.flags & vision::kBallBudgetHit);
  budget_hits_ += res.budget_hit ? 1 : 0;
  if (cost_->enabled()) CostModel::spin_cpu_until(cpu_start, cost_->cost(res.pixels, cost_scale_));
  if (extra_ > Duration::zero()) CostModel::spin_cpu_until(CostModel::thread_cpu(), extra_);
  if (res.ok) write_item(out, f.info.source_sequence);
  return res;
}

void TaskRunner::write_item(const vision::TrackOutput& o, std::uint64_t frame) noexcept {
  if (!db_ || item_ < 0) return;
  const auto& ob = o.object;
  switch (item_kind_) {
    case Item::ball: {
      ReflexBall b{};
      b.frame_seq = frame;
      b.found = ob.found;
      b.camera = camera_;
      b.image_x = ob.u;
      b.image_y = ob.v;
      b.radius_px = static_cast<float>(std::max(ob.bw, ob.bh)) * 0.5f;
      b.ground_x = ob.ground.x;
      b.ground_y = ob.ground.y;
      b.distance_m = ob.distance_m;
      b.confidence = ob.confidence;
      note(db_->put(item_, b));
      break;
    }
    case Item::goal: {
      ReflexGoal g{};
      g.found = ob.found;
      g.camera = camera_;
      g.image_x = ob.u;
      g.image_y = ob.v;
      g.ground_x = ob.ground.x;
      g.ground_y = ob.ground.y;
      g.distance_m = ob.distance_m;
      g.bearing_rad = std::atan2(ob.ground.y, ob.ground.x);
      g.confidence = ob.confidence;
      note(db_->put(item_, g));
      break;
    }
    case Item::lines: {
      ReflexFieldLines l{};
      l.frame_seq = frame;
      l.camera = camera_;
      const auto n = std::min<std::uint32_t>(o.lines.n_points, REFLEX_MAX_LINE_POINTS);
      l.count = n;
      for (std::uint32_t i = 0; i < n; ++i) {
        const auto& p = o.lines.points[i];
        l.points[i].x = p.ground.x;
        l.points[i].y = p.ground.y;
        l.points[i].classification = p.kind == vision::LineKind::curved ? REFLEX_LINE_CIRCLE
                                     : p.kind == vision::LineKind::straight ? REFLEX_LINE_FIELD
                                                                            : REFLEX_LINE_UNKNOWN;
      }
      note(db_->put(item_, l));
      break;
    }
    case Item::obstacles: {
      ReflexObstacles x{};
      x.frame_seq = frame;
      x.camera = camera_;
      const auto n = std::min<std::uint32_t>(o.obstacles.n_sectors, REFLEX_OBSTACLE_SECTORS);
      x.sector_count = n;
      if (n > 0) {
        x.first_sector_rad = o.obstacles.sectors[0].angle_from_rad;
        x.sector_width_rad = o.obstacles.sectors[0].angle_to_rad - o.obstacles.sectors[0].angle_from_rad;
      }
      for (std::uint32_t i = 0; i < n; ++i)
        x.nearest_m[i] = o.obstacles.sectors[i].found ? o.obstacles.sectors[i].distance_m : REFLEX_OBSTACLE_NONE;
      note(db_->put(item_, x));
      break;
    }
    case Item::none: break;
  }
}

}  // namespace reflex::pipeline
