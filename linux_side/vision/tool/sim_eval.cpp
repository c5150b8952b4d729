// Evaluation of the trackers against the simulator's ground truth.
#include "linux_side/vision/tool/sim_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "linux_side/sim/simulator.hpp"
#include "linux_side/vision/camera_ground.hpp"
#include "linux_side/vision/debug_view.hpp"
#include "linux_side/vision/line_tracker.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/region_tracker.hpp"

namespace reflex::vision::eval {

namespace {
using sim::CameraId;
using sim::ObjectKind;

void count(Rate& r, bool hit) {
  ++r.n;
  r.hit += hit ? 1 : 0;
}

struct Cam {
  std::unique_ptr<CameraGround> ground;
  std::vector<std::uint8_t> buf;
  ImageView view(int w, int h) const { return ImageView{buf.data(), buf.size(), w, h, 2 * w, PixelFormat::yuyv}; }
};

template <class T>
Result<std::unique_ptr<T>> need(Result<std::unique_ptr<T>> r, const char* what) {
  if (!r) return fail(r.error().code, std::string(what) + ": " + r.error().message);
  return r;
}

// Robot-relative obstacle truth check for one scan.
void score_obstacles(const sim::FrameTruth& t, CameraId cam, const ObstacleScanResult& res, const ObstacleScan& scan,
                     float max_range, Report::Obstacles& o) {
  struct Hit { double x, y, d; };
  Hit hits[kMaxSectors];
  int nh = 0;
  for (int i = 0; i < res.n_sectors; ++i) {
    const auto& s = res.sectors[static_cast<std::size_t>(i)];
    if (!s.found) continue;
    hits[nh++] = Hit{s.distance_m * std::cos(s.bearing_rad), s.distance_m * std::sin(s.bearing_rad), s.distance_m};
  }
  (void)scan;
  for (int i = 0; i < nh; ++i) {
    bool near_robot = false;
    for (const auto& ob : t.all()) {
      if (ob.kind != ObjectKind::robot) continue;
      if (std::hypot(hits[i].x - ob.x_m, hits[i].y - ob.y_m) - ob.radius_m <= 0.25) near_robot = true;
    }
    count(o.hits_true, near_robot);
  }
  for (const auto& ob : t.all()) {
    if (ob.kind != ObjectKind::robot || !ob.in(cam).visible || ob.in(cam).pixels < 30) continue;
    if (ob.nearest_m > max_range - 0.05 || ob.nearest_m < 0.3) continue;
    // Skip robots hidden behind a nearer one in about the same direction (the sector reports that one).
    bool shadowed = false;
    for (const auto& other : t.all())
      if (&other != &ob && other.kind == ObjectKind::robot && other.nearest_m < ob.nearest_m &&
          std::fabs(std::remainder(other.bearing_rad - ob.bearing_rad, 2 * M_PI)) < 0.35)
        shadowed = true;
    if (shadowed) continue;
    // Front camera: the robot's foot must be in the scanned image part.
    double best = 1e9;
    bool det = false;
    for (int i = 0; i < nh; ++i) {
      if (std::hypot(hits[i].x - ob.x_m, hits[i].y - ob.y_m) - ob.radius_m <= 0.25) {
        det = true;
        best = std::min(best, std::fabs(hits[i].d - ob.nearest_m));
      }
    }
    count(o.robots_detected, det);
    if (det) count(o.distance_ok, best <= 0.15 + 0.1 * ob.nearest_m);
  }
}
}  // namespace

Result<Report> run(const Options& opt) {
  auto spec0 = sim::load_sim(opt.sim_yaml);
  if (!spec0) return Unexpected<Error>{spec0.error()};
  if (auto v = validate(opt.colours); !v) return Unexpected<Error>{v.error()};
  const ColourTable table = compile(opt.colours);
  Report rep;
  const char* obj_names[4] = {"blue_goal", "yellow_goal", "blue_post", "yellow_post"};
  const ObjectKind obj_kinds[4] = {ObjectKind::blue_goal, ObjectKind::yellow_goal, ObjectKind::blue_post, ObjectKind::yellow_post};
  for (auto n : obj_names) rep.objects.push_back(Report::Object{n, {}, {}, {}});
  double img_err_sum[2] = {0, 0}, gnd_err_sum[2] = {0, 0};
  long gnd_n[2] = {0, 0};
  double cost_found[2] = {0, 0}, cost_absent[2] = {0, 0};
  long n_found[2] = {0, 0}, n_absent[2] = {0, 0};
  rep.obstacles[0].cost_min = rep.obstacles[1].cost_min = ~0u;
  if (!opt.png_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.png_dir, ec);
    if (ec) return fail(Errc::io, "cannot create " + opt.png_dir + ": " + ec.message());
  }
  const long total = static_cast<long>(opt.seeds.size()) * opt.frames;
  int failures_written[5] = {0, 0, 0, 0, 0};  // per object (goals, posts), ball
  std::optional<DebugWindow> window;
  if (opt.show) window = DebugWindow::open_if_display("reflex vision (front)");
  for (auto seed : opt.seeds) {
    auto spec = *spec0;
    spec.seed = seed;
    if (opt.noise_sigma >= 0) spec.effects.noise_sigma = opt.noise_sigma;
    auto simr = sim::Simulator::load(spec, opt.sim_yaml, opt.width, opt.height);
    if (!simr) return Unexpected<Error>{simr.error()};
    auto& sim = *simr;
    const int w = sim.width(), h = sim.height();
    Cam cam[2];
    for (int c = 0; c < 2; ++c) {
      auto g = CameraGround::create(sim.camera(static_cast<CameraId>(c)));
      if (!g) return Unexpected<Error>{g.error()};
      cam[c].ground = std::move(*g);
      cam[c].buf.assign(sim.frame_bytes(), 0);
    }
    RegionParams bp[2], op[4];
    region_params_for("ball_front", bp[0]);
    region_params_for("ball_omni", bp[1]);
    std::unique_ptr<RegionTracker> ball[2], obj[4];
    for (int c = 0; c < 2; ++c) {
      auto r = need(RegionTracker::create(bp[c], w, h, table, cam[c].ground.get()), "ball tracker");
      if (!r) return Unexpected<Error>{r.error()};
      ball[c] = std::move(*r);
    }
    for (int k = 0; k < 4; ++k) {
      region_params_for(obj_names[k], op[k]);
      auto r = need(RegionTracker::create(op[k], w, h, table, cam[0].ground.get()), obj_names[k]);
      if (!r) return Unexpected<Error>{r.error()};
      obj[k] = std::move(*r);
    }
    std::unique_ptr<ObstacleScan> scan[2];
    float max_range[2];
    for (int c = 0; c < 2; ++c) {
      ScanParams sp;
      scan_params_for(c == 0 ? "obstacles_front" : "obstacles_omni", sp);
      auto r = need(ObstacleScan::create(sp, w, h, table, cam[c].ground.get()), "obstacle scan");
      if (!r) return Unexpected<Error>{r.error()};
      scan[c] = std::move(*r);
      max_range[c] = 0;
      for (int ray = 0; ray < scan[c]->rays(); ++ray)
        for (auto* p = scan[c]->ray_begin(ray); p != scan[c]->ray_end(ray); ++p) max_range[c] = std::max(max_range[c], p->dist);
    }
    LineParams lp;
    line_params_for("lines_omni", lp);
    auto liner = need(LineTracker::create(lp, w, h, table, cam[1].ground.get()), "line tracker");
    if (!liner) return Unexpected<Error>{liner.error()};
    auto& lines = *liner;
    LineParams kp;
    line_params_for("kgoal_omni", kp);
    auto kgr = need(LineTracker::create(kp, w, h, table, cam[1].ground.get()), "kgoal tracker");
    if (!kgr) return Unexpected<Error>{kgr.error()};
    auto& kgoal = *kgr;
    auto kg_out = std::make_unique<TrackOutput>();

    TrackerState bs[2], os[4];
    auto out = std::make_unique<TrackOutput>();
    auto line_out = std::make_unique<TrackOutput>();
    ObstacleScanResult obs[2];
    const auto dt = std::chrono::duration_cast<Duration>(std::chrono::duration<double, std::milli>(opt.period_ms));
    for (int f = 0; f < opt.frames; ++f) {
      for (int k = 0; k < opt.steps_per_frame; ++k) sim.step(dt);
      for (int c = 0; c < 2; ++c)
        if (sim.render(static_cast<CameraId>(c), cam[c].buf) != sim::RenderError::ok) return fail(Errc::io, "render failed");
      const auto& t = sim.truth();
      const FrameInfo info{t.frame, TimePoint{t.sim_time}};
      ++rep.frames;
      ObjectResult br[2];
      // Ball.
      for (int c = 0; c < 2; ++c) {
        TrackerState next;
        ball[c]->find(cam[c].view(w, h), info, bs[c], br[c], next);
        bs[c] = next;
        const auto& ct = t.ball().in(static_cast<CameraId>(c));
        auto& B = rep.ball[c];
        if (!ct.visible) {
          count(B.silent_when_absent, !br[c].found);
          cost_absent[c] += br[c].pixels_visited;
          ++n_absent[c];
        } else if (ct.bbox.width() >= 4 && ct.bbox.height() >= 4) {
          count(B.found_when_visible, br[c].found);
          if (br[c].found) {
            cost_found[c] += br[c].pixels_visited;
            ++n_found[c];
            const double e = std::hypot(br[c].u - ct.centroid.u, br[c].v - ct.centroid.v);
            count(B.image_error_ok, e <= 2.0);
            img_err_sum[c] += e;
            B.max_image_error_px = std::max(B.max_image_error_px, e);
            if (br[c].on_ground) {
              const double ge = std::hypot(br[c].ground.x - t.ball().x_m, br[c].ground.y - t.ball().y_m) /
                                std::max(0.05, t.ball().distance_m);
              count(B.ground_error_ok, ge <= 0.10);
              gnd_err_sum[c] += ge;
              ++gnd_n[c];
            }
          }
        }
      }
      // Goals and posts (front).
      ObjectResult orr[4];
      int obj_fail[4] = {0, 0, 0, 0};  // 1 missed, 2 false
      for (int k = 0; k < 4; ++k) {
        TrackerState next;
        obj[k]->find(cam[0].view(w, h), info, os[k], orr[k], next);
        os[k] = next;
        const bool is_goal = k < 2;
        bool any_visible = false, clearly = false, inside = false;
        for (const auto& ob : t.all()) {
          if (ob.kind != obj_kinds[k]) continue;
          const auto& ct = ob.in(CameraId::front);
          if (!ct.visible) continue;
          any_visible = true;
          const bool big = is_goal ? ct.pixels >= 150 : (ct.pixels >= 20 && ct.bbox.height() >= 10);
          const bool cut = ct.bbox.x0 <= 0 || ct.bbox.x1 >= w - 1 || ct.bbox.y0 <= 0 || ct.bbox.y1 >= h - 1;
          if (big && (is_goal || !cut)) clearly = true;
          const double ou = orr[k].u, ov = orr[k].v;
          if (orr[k].found && ou >= ct.bbox.x0 - 2 && ou <= ct.bbox.x1 + 2 && ov >= ct.bbox.y0 - 2 && ov <= ct.bbox.y1 + 2)
            inside = true;
        }
        auto& O = rep.objects[static_cast<std::size_t>(k)];
        if (!any_visible) count(O.silent_when_absent, !orr[k].found);
        if (clearly) count(O.found_when_visible, orr[k].found);
        obj_fail[k] = (clearly && !orr[k].found) ? 1 : (!any_visible && orr[k].found) ? 2 : 0;
        if (orr[k].found && any_visible) count(O.position_ok, inside);
      }
      // Obstacles.
      for (int c = 0; c < 2; ++c) {
        ObjectResult sum;
        scan[c]->scan(cam[c].view(w, h), info, obs[c], sum);
        rep.obstacles[c].cost_min = std::min(rep.obstacles[c].cost_min, sum.pixels_visited);
        rep.obstacles[c].cost_max = std::max(rep.obstacles[c].cost_max, sum.pixels_visited);
        score_obstacles(t, static_cast<CameraId>(c), obs[c], *scan[c], max_range[c], rep.obstacles[c]);
      }
      // Lines (omni).
      lines->track(cam[1].view(w, h), info, TrackerState{}, *line_out);
      if (line_out->lines.n_points > 0) ++rep.lines.frames_with_lines;
      for (int i = 0; i < line_out->lines.n_points; ++i) {
        const auto& p = line_out->lines.points[static_cast<std::size_t>(i)];
        double best = 1e9;
        for (const auto& s : t.line_samples()) best = std::min(best, std::hypot(p.ground.x - s.x_m, p.ground.y - s.y_m));
        const sim::LineSample* nearest = nullptr;
        for (const auto& smp : t.line_samples()) {
          const double d = std::hypot(p.ground.x - smp.x_m, p.ground.y - smp.y_m);
          if (d <= best) nearest = &smp;
        }
        count(rep.lines.points_on_lines, best <= 0.10);
        if (nearest && best <= 0.10 && p.kind != LineKind::unclassified) {
          const bool curved = nearest->type == sim::LineType::circle || nearest->type == sim::LineType::corner_arc;
          count(rep.lines.kind_agrees, curved == (p.kind == LineKind::curved));
        }
      }
      // KGoal (omni): the goal line, when the goal is right behind it.
      kgoal->track(cam[1].view(w, h), info, TrackerState{}, *kg_out);
      int goal_samples = 0;
      double kg_best = 1e9;
      for (const auto& smp : t.line_samples()) {
        if (smp.type != sim::LineType::goal) continue;
        ++goal_samples;
        if (kg_out->object.found) {
          // Distance of the sample to the reported line (normal form through its foot point).
          const double a = std::atan2(kg_out->object.ground.y, kg_out->object.ground.x);
          kg_best = std::min(kg_best, std::fabs(smp.x_m * std::cos(a) + smp.y_m * std::sin(a) - kg_out->object.distance_m));
        }
      }
      if (kg_out->object.found) count(rep.lines.kgoal_on_goal_line, goal_samples > 0 && kg_best <= 0.15);
      bool goal_near = false;
      for (const auto& ob : t.all())
        if ((ob.kind == ObjectKind::blue_goal || ob.kind == ObjectKind::yellow_goal) && ob.in(CameraId::omni).visible) goal_near = true;
      if (goal_samples >= 10 && goal_near) count(rep.lines.kgoal_found_near, kg_out->object.found);
      // PNGs: every png_every frames, and (up to png_failures) frames where a visible ball was missed.
      auto write = [&](int c, const char* tag) -> Result<void> {
        std::vector<DebugObject> objs{{"ball", br[c]}};
        if (c == 0)
          for (int k = 0; k < 4; ++k) objs.push_back({obj_names[k], orr[k]});
        DebugScene sc{objs, scan[c].get(), &obs[c], c == 1 ? &line_out->lines : nullptr,
                      std::string(c == 0 ? "front" : "omni") + " seed " + std::to_string(seed) + " #" + std::to_string(f)};
        auto img = render_debug(cam[c].view(w, h), table, sc);
        if (!img) return Unexpected<Error>{img.error()};
        char name[96];
        std::snprintf(name, sizeof name, "/%s%s_s%llu_%05d.png", tag, c == 0 ? "front" : "omni", static_cast<unsigned long long>(seed), f);
        return write_png(*img, opt.png_dir + name);
      };
      if (window) {
        std::vector<DebugObject> objs{{"ball", br[0]}};
        for (int k = 0; k < 4; ++k) objs.push_back({obj_names[k], orr[k]});
        DebugScene sc{objs, scan[0].get(), &obs[0], nullptr, "front seed " + std::to_string(seed) + " #" + std::to_string(f)};
        if (auto img = render_debug(cam[0].view(w, h), table, sc); img) window->show(*img, 1);
      }
      if (!opt.png_dir.empty()) {
        for (int c = 0; c < 2; ++c) {
          const auto& ct = t.ball().in(static_cast<CameraId>(c));
          const bool missed = ct.visible && ct.bbox.width() >= 4 && ct.bbox.height() >= 4 && !br[c].found;
          if (f % std::max(1, opt.png_every) == 0) {
            if (auto wr = write(c, ""); !wr) return Unexpected<Error>{wr.error()};
          } else if (missed && failures_written[4] < opt.png_failures) {
            ++failures_written[4];
            if (auto wr = write(c, "miss_ball_"); !wr) return Unexpected<Error>{wr.error()};
          }
        }
        for (int k = 0; k < 4; ++k) {
          if (!obj_fail[k] || failures_written[k] >= opt.png_failures) continue;
          ++failures_written[k];
          const std::string tag = std::string(obj_fail[k] == 1 ? "miss_" : "false_") + obj_names[k] + "_";
          if (auto wr = write(0, tag.c_str()); !wr) return Unexpected<Error>{wr.error()};
        }
      }
      if (opt.progress && (rep.frames % 100 == 0 || rep.frames == total))
        std::fprintf(stderr, "\revaluating: %ld/%ld frames", rep.frames, total);
    }
  }
  if (opt.progress) std::fprintf(stderr, "\n");
  for (int c = 0; c < 2; ++c) {
    auto& B = rep.ball[c];
    B.mean_image_error_px = B.image_error_ok.n ? img_err_sum[c] / static_cast<double>(B.image_error_ok.n) : 0;
    B.mean_ground_error_rel = gnd_n[c] ? gnd_err_sum[c] / static_cast<double>(gnd_n[c]) : 0;
    B.mean_pixels_visited_found = n_found[c] ? cost_found[c] / static_cast<double>(n_found[c]) : 0;
    B.mean_pixels_visited_absent = n_absent[c] ? cost_absent[c] / static_cast<double>(n_absent[c]) : 0;
  }
  return rep;
}

std::string to_table(const Report& r) {
  std::string s;
  char b[256];
  auto row = [&](const char* what, const Rate& x) {
    std::snprintf(b, sizeof b, "  %-44s %7.3f%%  (%ld / %ld)\n", what, 100 * x.rate(), x.hit, x.n);
    s += b;
  };
  std::snprintf(b, sizeof b, "vision vs ground truth: %ld frames\n", r.frames);
  s += b;
  for (int c = 0; c < 2; ++c) {
    const auto& B = r.ball[c];
    s += c == 0 ? "ball (front)\n" : "ball (omni)\n";
    row("found when visible and >= 4 px", B.found_when_visible);
    row("image error <= 2 px", B.image_error_ok);
    row("ground error <= 10% of distance", B.ground_error_ok);
    row("no ball reported when absent", B.silent_when_absent);
    std::snprintf(b, sizeof b, "  %-44s %.2f px mean, %.2f px max; ground %.1f%% mean\n", "errors", B.mean_image_error_px,
                  B.max_image_error_px, 100 * B.mean_ground_error_rel);
    s += b;
    std::snprintf(b, sizeof b, "  %-44s %.0f found, %.0f absent\n", "mean pixels visited", B.mean_pixels_visited_found,
                  B.mean_pixels_visited_absent);
    s += b;
  }
  for (const auto& o : r.objects) {
    s += o.name + " (front)\n";
    row("found when clearly visible", o.found_when_visible);
    row("centre inside the truth's box", o.position_ok);
    row("nothing reported when absent", o.silent_when_absent);
  }
  for (int c = 0; c < 2; ++c) {
    const auto& O = r.obstacles[c];
    s += c == 0 ? "obstacles (front)\n" : "obstacles (omni)\n";
    row("robots in range detected", O.robots_detected);
    row("distance within 0.15 m + 10%", O.distance_ok);
    row("sector hits on a robot", O.hits_true);
    std::snprintf(b, sizeof b, "  %-44s %u .. %u\n", "pixels read per scan (min .. max)", O.cost_min, O.cost_max);
    s += b;
  }
  s += "field lines (omni)\n";
  row("line points within 0.1 m of a line", r.lines.points_on_lines);
  row("straight/curved agrees with the line type", r.lines.kind_agrees);
  row("KGoal: reported line is the goal line", r.lines.kgoal_on_goal_line);
  row("KGoal: found when goal line and goal seen", r.lines.kgoal_found_near);
  return s;
}

std::string to_json(const Report& r) {
  using nlohmann::json;
  auto rate = [](const Rate& x) { return json{{"n", x.n}, {"hit", x.hit}, {"rate", x.rate()}}; };
  json j;
  j["frames"] = r.frames;
  for (int c = 0; c < 2; ++c) {
    const auto& B = r.ball[c];
    j["ball"][c == 0 ? "front" : "omni"] = {{"found_when_visible", rate(B.found_when_visible)},
                                            {"image_error_ok", rate(B.image_error_ok)},
                                            {"ground_error_ok", rate(B.ground_error_ok)},
                                            {"silent_when_absent", rate(B.silent_when_absent)},
                                            {"mean_image_error_px", B.mean_image_error_px},
                                            {"max_image_error_px", B.max_image_error_px},
                                            {"mean_ground_error_rel", B.mean_ground_error_rel},
                                            {"mean_pixels_visited_found", B.mean_pixels_visited_found},
                                            {"mean_pixels_visited_absent", B.mean_pixels_visited_absent}};
  }
  for (const auto& o : r.objects)
    j["objects"][o.name] = {{"found_when_visible", rate(o.found_when_visible)}, {"position_ok", rate(o.position_ok)},
                            {"silent_when_absent", rate(o.silent_when_absent)}};
  for (int c = 0; c < 2; ++c) {
    const auto& O = r.obstacles[c];
    j["obstacles"][c == 0 ? "front" : "omni"] = {{"robots_detected", rate(O.robots_detected)},
                                                 {"distance_ok", rate(O.distance_ok)},
                                                 {"hits_true", rate(O.hits_true)},
                                                 {"cost_min", O.cost_min},
                                                 {"cost_max", O.cost_max}};
  }
  j["lines"] = {{"points_on_lines", rate(r.lines.points_on_lines)},
                {"kind_agrees", rate(r.lines.kind_agrees)},
                {"frames_with_lines", r.lines.frames_with_lines},
                {"kgoal_on_goal_line", rate(r.lines.kgoal_on_goal_line)},
                {"kgoal_found_near", rate(r.lines.kgoal_found_near)}};
  return j.dump(2);
}

}  // namespace reflex::vision::eval
