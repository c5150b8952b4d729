// The work of one vision task: tracker + cost emulation + RTDB item (see task_runner.hpp).
#include "rt/tasks/task_runner.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/vision/ball_detector.hpp"
#include "linux_side/vision/tracker_registry.hpp"

namespace reflex::tasks {

using pipeline::EmulationConfig;
using pipeline::RobotConfig;
using pipeline::VisionAssets;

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
  setup.ball = ca.vision.has_ball ? &ca.vision.ball : nullptr;
  setup.self_mask = ca.vision.self_mask;
  auto t = vision::make_tracker(p.tracker, setup);
  if (!t) return fail(t.error().code, "process " + p.name + ": " + t.error().message);
  r->tracker_ = std::move(*t);
  r->out_ = std::make_unique<vision::TrackOutput>();
  r->cost_ = std::make_unique<CostModel>(cfg.emulate, static_cast<std::uint64_t>(index) + 1);
  r->db_ = db;
  const auto* desc = vision::find_tracker(p.tracker);
  if (!desc) return fail(Errc::not_found, "process " + p.name + ": unknown tracker '" + p.tracker + "'");
  r->output_ = desc->output;
  if (db) {
    r->item_ = db->item_id(std::string(desc->item));
    if (r->item_ < 0)
      return fail(Errc::not_found, "process " + p.name + ": RTDB item " + std::string(desc->item) + " is not in " +
                                       (cfg.rtdb_conf.empty() ? std::string("the RTDB config") : cfg.rtdb_conf));
  }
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
  res.found = res.ok && (output_ == vision::TrackerOutput::obstacles ? true : out.object.found);
  if (output_ == vision::TrackerOutput::lines) res.found = res.ok && out.lines.n_points > 0;
  res.pixels = out.object.pixels_visited;
  res.budget_hit = res.ok && output_ == vision::TrackerOutput::ball && (out.object.flags & vision::kBallBudgetHit);
  budget_hits_ += res.budget_hit ? 1 : 0;
  if (cost_->enabled()) CostModel::spin_cpu_until(cpu_start, cost_->cost(res.pixels, cost_scale_));
  if (extra_ > Duration::zero()) CostModel::spin_cpu_until(CostModel::thread_cpu(), extra_);
  if (res.ok) {
    const auto before = rtdb_errors_;
    write_item(out, f.info.source_sequence);
    res.rtdb_failed = rtdb_errors_ != before;
  }
  return res;
}

void TaskRunner::write_item(const vision::TrackOutput& o, std::uint64_t frame) noexcept {
  if (!db_ || item_ < 0) return;
  const auto& ob = o.object;
  switch (output_) {
    case vision::TrackerOutput::ball: {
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
    case vision::TrackerOutput::goal: {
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
    case vision::TrackerOutput::lines: {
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
    case vision::TrackerOutput::obstacles: {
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
  }
}

}  // namespace reflex::tasks
