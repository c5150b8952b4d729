// Evaluation of the robot's vision (pipeline::VisionAssets + TaskRunner) against the simulator's
// ground truth, next to a naive OpenCV ball detector; and the effects sweep.
#include "linux_side/vision/tool/sim_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "linux_side/pipeline/config.hpp"
#include "linux_side/pipeline/assets.hpp"
#include "rt/tasks/task_runner.hpp"
#include "linux_side/sim/simulator.hpp"
#include "linux_side/vision/debug_view.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/stats.hpp"
#include "linux_side/vision/tracker_registry.hpp"

namespace reflex::vision::eval {

namespace {
using sim::CameraId;
using sim::ObjectKind;

void count(Rate& r, bool hit) {
  ++r.n;
  r.hit += hit ? 1 : 0;
}

double cpu_us() { return std::chrono::duration<double, std::micro>(tasks::CostModel::thread_cpu()).count(); }

// The naive OpenCV ball detector a team writes first: YUYV -> BGR -> HSV, one orange range,
// the largest 8-connected blob (>= 4 px), its centroid. [non-rt]
class NaiveBall {
 public:
  bool detect(const std::uint8_t* yuyv, int w, int h, float& u, float& v) {
    const cv::Mat in(h, w, CV_8UC2, const_cast<std::uint8_t*>(yuyv));
    cv::cvtColor(in, bgr_, cv::COLOR_YUV2BGR_YUYV);
    cv::cvtColor(bgr_, hsv_, cv::COLOR_BGR2HSV);
    cv::inRange(hsv_, cv::Scalar(3, 110, 60), cv::Scalar(22, 255, 255), mask_);
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    int best = -1, area = 3;
    for (int i = 1; i < n; ++i)
      if (stats_.at<int>(i, cv::CC_STAT_AREA) > area) area = stats_.at<int>(i, cv::CC_STAT_AREA), best = i;
    if (best < 0) return false;
    u = static_cast<float>(centroids_.at<double>(best, 0));
    v = static_cast<float>(centroids_.at<double>(best, 1));
    return true;
  }

 private:
  cv::Mat bgr_, hsv_, mask_, labels_, stats_, centroids_;
};

// The ball's truth in one camera: is it clearly visible, where is its centre, how large.
struct BallTruth {
  bool visible = false, any = false;
  double u = 0, v = 0, r = 0;
};
BallTruth ball_truth(const sim::Simulator& sim, CameraId cam) {
  const auto& t = sim.truth();
  const auto& ct = t.ball().in(cam);
  const int width = sim.width(), height = sim.height();
  BallTruth b;
  b.any = ct.visible;
  if (!ct.visible || !ct.centre_projects) return b;
  b.u = ct.centre.u;
  b.v = ct.centre.v;
  b.r = sim.ground(cam).sphere_radius_px(static_cast<float>(b.u), static_cast<float>(b.v), static_cast<float>(t.ball().radius_m));
  if (!(b.r > 0)) b.r = std::sqrt(static_cast<double>(ct.projected_pixels) / 3.14159265358979);
  // Clearly visible: centre in the image, at least half of the disc in view (not cut off by the
  // image edge or hidden), >= 4 px across at 320 wide (the same balls at every resolution).
  const bool centre_in = b.u >= 0 && b.v >= 0 && b.u <= width - 1 && b.v <= height - 1;
  b.visible = centre_in && ct.pixels >= 0.5 * 3.14159265358979 * b.r * b.r && 2 * b.r >= 4.0 * width / 320.0;
  return b;
}

void score_ball(BallScore& s, const BallTruth& bt, bool found, float u, float v, double us, const sim::FrameTruth& t,
                const ObjectResult* res, double err_sum[2], long& err_n) {
  s.mean_us += us;
  s.max_us = std::max(s.max_us, us);
  const double e = found && bt.any ? std::hypot(u - bt.u, v - bt.v) : 1e9;
  const bool at_ball = e <= std::max(1.5, bt.r);  // the detection lies on the ball's image
  if (!bt.any) count(s.silent_absent, !found);
  if (found && bt.any) count(s.wrong_place, !at_ball);
  if (bt.visible) {
    count(s.found, found && at_ball);
    const double d = t.ball().distance_m;
    count(d < 3 ? s.found_near : d < 6 ? s.found_mid : s.found_far, found && at_ball);
    if (found && at_ball) {
      err_sum[0] += e;
      ++err_n;
      s.max_error_px = std::max(s.max_error_px, e);
      if (res && res->on_ground) {
        const double ge = std::hypot(res->ground.x - t.ball().x_m, res->ground.y - t.ball().y_m) / std::max(0.05, t.ball().distance_m);
        count(s.ground_ok, ge <= 0.10);
      }
    }
  }
}

// Obstacle scan vs the truth: hits near robots, goals and posts (or behind a robot that hides the
// floor there) are true; frames with nothing in range must have no hit at all.
void score_obstacles(const sim::FrameTruth& t, CameraId cam, const ObstacleScanResult& res, float max_range,
                     Report::Obstacles& o, long& false_sectors) {
  auto near_object = [&](double x, double y) {
    for (const auto& ob : t.all()) {
      const double d = std::hypot(x - ob.x_m, y - ob.y_m);
      switch (ob.kind) {
        case ObjectKind::robot: if (d - ob.radius_m <= 0.25) return true; break;
        case ObjectKind::blue_goal:
        case ObjectKind::yellow_goal: if (d <= ob.radius_m + 0.9) return true; break;
        case ObjectKind::blue_post:
        case ObjectKind::yellow_post: if (d <= 0.35) return true; break;
        case ObjectKind::ball: break;
      }
    }
    // A ray that passes beside a robot's foot meets its body higher up, which the floor model
    // places behind the robot: the floor beyond is hidden, so the hit is on that robot.
    const double hd = std::hypot(x, y);
    for (const auto& ob : t.all()) {
      if (ob.kind != ObjectKind::robot || ob.nearest_m > hd) continue;
      const double along = std::clamp((ob.x_m * x + ob.y_m * y) / std::max(hd * hd, 1e-9), 0.0, 1.0);
      if (std::hypot(ob.x_m - along * x, ob.y_m - along * y) <= ob.radius_m + 0.05) return true;
    }
    return false;
  };
  bool anything_in_range = false;
  for (const auto& ob : t.all())
    if (ob.kind != ObjectKind::ball && ob.nearest_m <= max_range + 0.3) anything_in_range = true;
  struct Hit {
    double x, y, d;
  };
  Hit hits[kMaxSectors];
  int nh = 0;
  for (int i = 0; i < res.n_sectors; ++i) {
    const auto& s = res.sectors[static_cast<std::size_t>(i)];
    if (!s.found) continue;
    hits[nh++] = Hit{s.distance_m * std::cos(s.bearing_rad), s.distance_m * std::sin(s.bearing_rad), s.distance_m};
  }
  for (int i = 0; i < nh; ++i) {
    const bool ok = near_object(hits[i].x, hits[i].y);
    count(o.hits_true, ok);
    false_sectors += ok ? 0 : 1;
  }
  if (!anything_in_range) count(o.frames_clear, nh == 0);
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

void score_lines(const sim::FrameTruth& t, const LineSet& ls, Report::Lines& L) {
  if (ls.n_points > 0) ++L.frames_with_lines;
  for (int i = 0; i < ls.n_points; ++i) {
    const auto& p = ls.points[static_cast<std::size_t>(i)];
    double best = 1e9;
    const sim::LineSample* nearest = nullptr;
    for (const auto& smp : t.line_samples()) {
      const double d = std::hypot(p.ground.x - smp.x_m, p.ground.y - smp.y_m);
      if (d < best) best = d, nearest = &smp;
    }
    count(L.points_on_lines, best <= 0.10);
    if (nearest && best <= 0.10 && p.kind != LineKind::unclassified) {
      const bool curved = nearest->type == sim::LineType::circle || nearest->type == sim::LineType::corner_arc;
      count(L.kind_agrees, curved == (p.kind == LineKind::curved));
    }
  }
}

void score_kgoal(const sim::FrameTruth& t, const ObjectResult& kg, Report::Lines& L) {
  int goal_samples = 0;
  double best = 1e9;
  for (const auto& smp : t.line_samples()) {
    if (smp.type != sim::LineType::goal) continue;
    ++goal_samples;
    if (kg.found) {
      const double a = std::atan2(kg.ground.y, kg.ground.x);
      best = std::min(best, std::fabs(smp.x_m * std::cos(a) + smp.y_m * std::sin(a) - kg.distance_m));
    }
  }
  if (kg.found) count(L.kgoal_on_goal_line, goal_samples > 0 && best <= 0.15);
  bool goal_near = false;
  for (const auto& ob : t.all())
    if ((ob.kind == ObjectKind::blue_goal || ob.kind == ObjectKind::yellow_goal) && ob.in(CameraId::omni).visible) goal_near = true;
  if (goal_samples >= 10 && goal_near) count(L.kgoal_found_near, kg.found);
}

// Goals and posts (front): 1 missed, 2 false, 0 fine.
int score_object(const sim::FrameTruth& t, ObjectKind kind, const ObjectResult& o, int w, int h, Report::Object& O) {
  const bool is_goal = kind == ObjectKind::blue_goal || kind == ObjectKind::yellow_goal;
  bool any_visible = false, clearly = false, inside = false;
  const double k = w / 320.0;
  for (const auto& ob : t.all()) {
    if (ob.kind != kind) continue;
    const auto& ct = ob.in(CameraId::front);
    if (!ct.visible) continue;
    any_visible = true;
    const bool big = is_goal ? ct.pixels >= 150 * k * k : (ct.pixels >= 20 * k * k && ct.bbox.height() >= 10 * k);
    const bool cut = ct.bbox.x0 <= 0 || ct.bbox.x1 >= w - 1 || ct.bbox.y0 <= 0 || ct.bbox.y1 >= h - 1;
    if (big && (is_goal || !cut)) clearly = true;
    const double ou = o.u, ov = o.v;
    if (o.found && ou >= ct.bbox.x0 - 2 && ou <= ct.bbox.x1 + 2 && ov >= ct.bbox.y0 - 2 && ov <= ct.bbox.y1 + 2) inside = true;
  }
  if (!any_visible) count(O.silent_when_absent, !o.found);
  if (clearly) count(O.found_when_visible, o.found);
  if (o.found && any_visible) count(O.position_ok, inside);
  return (clearly && !o.found) ? 1 : (!any_visible && o.found) ? 2 : 0;
}

// The robot's processes, by tracker kind, built the way the pipeline builds them.
struct Robot {
  pipeline::RobotConfig cfg;
  std::unique_ptr<pipeline::VisionAssets> assets;
  std::map<std::string, std::unique_ptr<tasks::TaskRunner>> runners;  // by tracker kind
  int cam_index[2] = {-1, -1};                                          // front, omni -> config camera
  std::unique_ptr<Tracker> scans[2];                                    // for ranges and drawing only
  std::unique_ptr<Tracker> ball_twin[2];  // the ball trackers again (same setup): timing repeats only
  float max_range[2] = {0, 0};
};

Result<Robot> make_robot(const Options& opt, const sim::SimSpec& spec) {
  Robot r;
  auto cfg = pipeline::load_config(opt.robot_yaml);
  if (!cfg) return Unexpected<Error>{cfg.error()};
  r.cfg = std::move(*cfg);
  r.cfg.emulate.enabled = false;
  if (!opt.colours.empty()) r.cfg.colours = opt.colours;
  for (auto& c : r.cfg.cameras) {
    c.width = opt.width;
    c.height = opt.height;
    c.source = pipeline::SourceKind::synthetic;
  }
  r.cam_index[0] = r.cfg.camera_index("front");
  r.cam_index[1] = r.cfg.camera_index("omni");
  if (r.cam_index[0] < 0 || r.cam_index[1] < 0) return fail(Errc::invalid_argument, opt.robot_yaml + ": needs cameras front and omni");
  auto a = pipeline::VisionAssets::load(r.cfg);
  if (!a) return Unexpected<Error>{a.error()};
  r.assets = std::move(*a);
  for (int c = 0; c < 2; ++c) {
    auto& ca = r.assets->cameras[static_cast<std::size_t>(r.cam_index[c])];
    if (!opt.self_mask) ca.vision.self_mask.clear();
    // The simulator delivers this range: a camera file says so with colour_range (here: as if it did).
    if (ca.vision.range != spec.effects.colour_range) {
      ca.vision.range = spec.effects.colour_range;
      *ca.table = compile(ca.colours, ca.vision.range);
    }
  }
  for (int i = 0; i < static_cast<int>(r.cfg.processes.size()); ++i) {
    auto t = tasks::TaskRunner::create(r.cfg, i, *r.assets, nullptr);
    if (!t) return Unexpected<Error>{t.error()};
    r.runners[r.cfg.processes[static_cast<std::size_t>(i)].tracker] = std::move(*t);
  }
  for (const char* k : {"ball_front", "ball_omni", "obstacles_front", "obstacles_omni", "blue_goal", "yellow_goal", "blue_post",
                        "yellow_post", "lines_omni", "kgoal_omni"})
    if (!r.runners.count(k)) return fail(Errc::invalid_argument, opt.robot_yaml + ": no process runs tracker " + k);
  for (int c = 0; c < 2; ++c) {
    const auto& ca = r.assets->cameras[static_cast<std::size_t>(r.cam_index[c])];
    TrackerSetup s{opt.width, opt.height, ca.table.get(), ca.ground.get(), ca.vision.has_scan ? &ca.vision.scan : nullptr,
                   ca.vision.self_mask};
    auto t = make_tracker(c == 0 ? "obstacles_front" : "obstacles_omni", s);
    if (!t) return Unexpected<Error>{t.error()};
    r.scans[c] = std::move(*t);
    s.ball = ca.vision.has_ball ? &ca.vision.ball : nullptr;  // as the runner sets it up
    auto twin = make_tracker(c == 0 ? "ball_front" : "ball_omni", s);
    if (!twin) return Unexpected<Error>{twin.error()};
    r.ball_twin[c] = std::move(*twin);
    const auto& sc = static_cast<const ObstacleScan&>(*r.scans[c]);
    for (int ray = 0; ray < sc.rays(); ++ray)
      for (auto* p = sc.ray_begin(ray); p != sc.ray_end(ray); ++p)
        if (!p->beyond) r.max_range[c] = std::max(r.max_range[c], p->dist);  // where a hit can start
  }
  return r;
}

FrameRef frame_ref(const std::vector<std::uint8_t>& buf, int w, int h, std::uint64_t seq, TimePoint t) {
  FrameRef f;
  f.info.sequence = seq;
  f.info.source_sequence = seq;
  f.info.capture_time = t;
  f.info.bytes_used = static_cast<std::uint32_t>(buf.size());
  f.data = buf.data();
  f.bytes = buf.size();
  f.width = static_cast<std::uint32_t>(w);
  f.height = static_cast<std::uint32_t>(h);
  f.stride = static_cast<std::uint32_t>(2 * w);
  f.fourcc = static_cast<std::uint32_t>(PixelFormat::yuyv);
  f.sequence = seq;
  return f;
}

void finish(BallScore& s, long frames, const double err_sum[2], long err_n, double pixels_sum) {
  s.mean_us = frames ? s.mean_us / static_cast<double>(frames) : 0;
  s.mean_error_px = err_n ? err_sum[0] / static_cast<double>(err_n) : 0;
  s.mean_pixels = frames ? pixels_sum / static_cast<double>(frames) : 0;
}

constexpr const char* kObjNames[4] = {"blue_goal", "yellow_goal", "blue_post", "yellow_post"};
constexpr ObjectKind kObjKinds[4] = {ObjectKind::blue_goal, ObjectKind::yellow_goal, ObjectKind::blue_post, ObjectKind::yellow_post};
constexpr const char* kBallKind[2] = {"ball_front", "ball_omni"};
constexpr const char* kScanKind[2] = {"obstacles_front", "obstacles_omni"};

// One rendered frame of both cameras, as the trackers and the scorers see it.
struct EvalFrame {
  sim::Simulator& sim;
  std::vector<std::uint8_t>* buf;  // [2]: front, omni
  int w, h;
  std::uint64_t seed;
  int index;
  FrameRef ref[2];
};

// The evaluation's state over every seed: the robot's runners, the report and its sums.
struct Evaluation {
  const Options& opt;
  Robot& robot;
  Report rep;
  double err[2][2] = {{0, 0}, {0, 0}}, nerr[2][2] = {{0, 0}, {0, 0}}, pixels[2] = {0, 0};
  long err_n[2] = {0, 0}, nerr_n[2] = {0, 0}, false_sectors[2] = {0, 0};
  int failures_written[7] = {0, 0, 0, 0, 0, 0, 0};  // ball, goals and posts, obstacles front and omni
  bool false_obstacle[2] = {false, false};         // this frame: a sector hit on nothing
  std::optional<DebugWindow> window;
  NaiveBall naive[2];
  std::vector<double> first_ratio[2];  // naive / reflex CPU time of each frame's first runs

  tasks::TaskRunner& runner(const char* kind) { return *robot.runners[kind]; }

  // "Never slower on any frame": one CPU-time sample per frame is spoilt now and then by a stall of
  // the machine (tens of ms on a VM), so for this comparison (not the mean) each detector runs
  // kTimingRuns times on the frame and their fastest runs are compared; reflex's repeats run a twin
  // of the robot's tracker from the runner's state before the frame (the same search).
  static constexpr int kTimingRuns = 3;
  std::unique_ptr<TrackOutput> twin_out = std::make_unique<TrackOutput>();
  void compare_fastest(const EvalFrame& fr, int c, const TrackerState& before, double us, double nus) {
    const FrameRef& f = fr.ref[c];
    const ImageView view{f.data, f.bytes, static_cast<int>(f.width), static_cast<int>(f.height), static_cast<int>(f.stride),
                         static_cast<PixelFormat>(f.fourcc)};
    const FrameInfo info{f.info.source_sequence, f.info.capture_time};
    for (int k = 1; k < kTimingRuns; ++k) {
      double t = cpu_us();
      (void)robot.ball_twin[c]->track(view, info, before, *twin_out);
      us = std::min(us, cpu_us() - t);
      float u = 0, v = 0;
      t = cpu_us();
      (void)naive[c].detect(fr.buf[c].data(), fr.w, fr.h, u, v);
      nus = std::min(nus, cpu_us() - t);
    }
    auto& B = rep.ball[c];
    const double ratio = nus / std::max(us, 1e-3);
    B.slowest_ratio = rep.frames == 1 ? ratio : std::min(B.slowest_ratio, ratio);
    B.slower_frames += us > nus ? 1 : 0;
  }

  // Ball: the robot's runner, then the naive detector, on the same frame. Returns whether the
  // visible ball was missed in camera c.
  bool score_ball_in(const EvalFrame& fr, int c) {
    auto& r = runner(kBallKind[c]);
    const TrackerState before = r.last().state;  // the runner's state going into this frame
    const double t0 = cpu_us();
    const auto rr = r.run(fr.ref[c], tasks::CostModel::thread_cpu());
    const double us = cpu_us() - t0;
    const ObjectResult& br = r.last().object;
    const BallTruth bt = ball_truth(fr.sim, static_cast<CameraId>(c));
    auto& B = rep.ball[c];
    score_ball(B, bt, br.found, br.u, br.v, us, fr.sim.truth(), &br, err[c], err_n[c]);
    pixels[c] += br.pixels_visited;
    B.max_pixels = std::max(B.max_pixels, static_cast<double>(br.pixels_visited));
    B.budget_hits += rr.budget_hit ? 1 : 0;
    if (opt.naive) {
      float u = 0, v = 0;
      const double n0 = cpu_us();
      const bool nf = naive[c].detect(fr.buf[c].data(), fr.w, fr.h, u, v);
      const double nus = cpu_us() - n0;
      score_ball(rep.naive[c], bt, nf, u, v, nus, fr.sim.truth(), nullptr, nerr[c], nerr_n[c]);
      first_ratio[c].push_back(nus / std::max(us, 1e-3));
      compare_fastest(fr, c, before, us, nus);
    }
    return bt.visible && !(br.found && std::hypot(br.u - bt.u, br.v - bt.v) <= std::max(1.5, bt.r));
  }

  // Goals and posts (front), obstacles (both), lines and KGoal (omni). obj_fail: per goal/post,
  // 0 right, 1 missed, 2 false.
  void score_the_rest(const EvalFrame& fr, int obj_fail[4]) {
    const auto& t = fr.sim.truth();
    for (int k = 0; k < 4; ++k) {
      auto& r = runner(kObjNames[k]);
      (void)r.run(fr.ref[0], tasks::CostModel::thread_cpu());
      obj_fail[k] = score_object(t, kObjKinds[k], r.last().object, fr.w, fr.h, rep.objects[static_cast<std::size_t>(k)]);
    }
    for (int c = 0; c < 2; ++c) {
      auto& r = runner(kScanKind[c]);
      (void)r.run(fr.ref[c], tasks::CostModel::thread_cpu());
      const auto px = r.last().object.pixels_visited;
      rep.obstacles[c].cost_min = std::min(rep.obstacles[c].cost_min, px);
      rep.obstacles[c].cost_max = std::max(rep.obstacles[c].cost_max, px);
      const long before = false_sectors[c];
      score_obstacles(t, static_cast<CameraId>(c), r.last().obstacles, robot.max_range[c], rep.obstacles[c], false_sectors[c]);
      false_obstacle[c] = false_sectors[c] != before;
    }
    auto& lines = runner("lines_omni");
    (void)lines.run(fr.ref[1], tasks::CostModel::thread_cpu());
    score_lines(t, lines.last().lines, rep.lines);
    auto& kgoal = runner("kgoal_omni");
    (void)kgoal.run(fr.ref[1], tasks::CostModel::thread_cpu());
    score_kgoal(t, kgoal.last().object, rep.lines);
  }

  // The annotated frame of camera c as PNG, named by tag, camera, seed and frame.
  Result<void> write(const EvalFrame& fr, int c, const std::string& tag) {
    const auto& ca = robot.assets->cameras[static_cast<std::size_t>(robot.cam_index[c])];
    std::vector<DebugObject> objs{{"ball", runner(kBallKind[c]).last().object}};
    if (c == 0)
      for (int k = 0; k < 4; ++k) objs.push_back({kObjNames[k], runner(kObjNames[k]).last().object});
    // Where the ball really is (a missed one is hard to find by eye: a few dim pixels).
    if (const BallTruth bt = ball_truth(fr.sim, static_cast<CameraId>(c)); bt.any && bt.r > 0) {
      ObjectResult t;
      t.found = true;
      t.u = static_cast<float>(bt.u), t.v = static_cast<float>(bt.v);
      const int r = std::max(2, static_cast<int>(std::lround(bt.r)) + 2);
      t.bx = static_cast<std::int32_t>(std::lround(bt.u)) - r, t.by = static_cast<std::int32_t>(std::lround(bt.v)) - r;
      t.bw = t.bh = 2 * r + 1;
      t.confidence = 1;
      objs.push_back({"truth", t});
    }
    const auto& scan = static_cast<const ObstacleScan&>(*robot.scans[c]);
    DebugScene sc{objs, &scan, &runner(kScanKind[c]).last().obstacles, c == 1 ? &runner("lines_omni").last().lines : nullptr,
                  std::string(c == 0 ? "front" : "omni") + " seed " + std::to_string(fr.seed) + " #" + std::to_string(fr.index)};
    const ImageView view{fr.buf[c].data(), fr.buf[c].size(), fr.w, fr.h, 2 * fr.w, PixelFormat::yuyv};
    auto img = render_debug(view, *ca.table, sc);
    if (!img) return Unexpected<Error>{img.error()};
    char name[128];
    std::snprintf(name, sizeof name, "/%s%s_s%llu_%05d.png", tag.c_str(), c == 0 ? "front" : "omni",
                  static_cast<unsigned long long>(fr.seed), fr.index);
    return write_png(*img, opt.png_dir + name);
  }

  // --show: the annotated front camera in the window.
  void show(const EvalFrame& fr) {
    const auto& ca = robot.assets->cameras[static_cast<std::size_t>(robot.cam_index[0])];
    std::vector<DebugObject> objs{{"ball", runner("ball_front").last().object}};
    const auto& scan = static_cast<const ObstacleScan&>(*robot.scans[0]);
    DebugScene sc{objs, &scan, &runner("obstacles_front").last().obstacles, nullptr, "front #" + std::to_string(fr.index)};
    const ImageView view{fr.buf[0].data(), fr.buf[0].size(), fr.w, fr.h, 2 * fr.w, PixelFormat::yuyv};
    if (auto img = render_debug(view, *ca.table, sc); img) window->show(*img, 1);
  }

  // PNGs: every png_every frames, and (up to png_failures) frames with a missed or false result.
  Result<void> write_pngs(const EvalFrame& fr, const bool missed[2], const int obj_fail[4]) {
    const auto& t = fr.sim.truth();
    for (int c = 0; c < 2; ++c) {
      const bool false_ball = !t.ball().in(static_cast<CameraId>(c)).visible && runner(kBallKind[c]).last().object.found;
      if (fr.index % std::max(1, opt.png_every) == 0) {
        if (auto wr = write(fr, c, ""); !wr) return wr;
      } else if ((missed[c] || false_ball) && failures_written[0] < opt.png_failures) {
        ++failures_written[0];
        if (auto wr = write(fr, c, missed[c] ? "miss_ball_" : "false_ball_"); !wr) return wr;
      }
    }
    for (int k = 0; k < 4; ++k) {
      if (!obj_fail[k] || failures_written[k + 1] >= opt.png_failures) continue;
      ++failures_written[k + 1];
      const std::string tag = std::string(obj_fail[k] == 1 ? "miss_" : "false_") + kObjNames[k] + "_";
      if (auto wr = write(fr, 0, tag); !wr) return wr;
    }
    for (int c = 0; c < 2; ++c) {
      if (!false_obstacle[c] || failures_written[5 + c] >= opt.png_failures) continue;
      ++failures_written[5 + c];
      if (auto wr = write(fr, c, "false_obstacle_"); !wr) return wr;
    }
    return {};
  }

  // One frame: render both cameras, run and score every tracker, write what is asked for.
  Result<void> frame(sim::Simulator& sim, std::vector<std::uint8_t> buf[2], std::uint64_t seed, int f) {
    const auto dt = std::chrono::duration_cast<Duration>(std::chrono::duration<double, std::milli>(opt.period_ms));
    for (int k = 0; k < opt.steps_per_frame; ++k) sim.step(dt);
    for (int c = 0; c < 2; ++c)
      if (sim.render(static_cast<CameraId>(c), buf[c]) != sim::RenderError::ok) return fail(Errc::io, "render failed");
    const auto& t = sim.truth();
    const TimePoint stamp{t.sim_time};
    ++rep.frames;
    const int w = sim.width(), h = sim.height();
    EvalFrame fr{sim, buf, w, h, seed, f, {frame_ref(buf[0], w, h, t.frame, stamp), frame_ref(buf[1], w, h, t.frame, stamp)}};
    const bool missed[2] = {score_ball_in(fr, 0), score_ball_in(fr, 1)};
    int obj_fail[4] = {0, 0, 0, 0};
    score_the_rest(fr, obj_fail);
    if (window) show(fr);
    if (!opt.png_dir.empty())
      if (auto wr = write_pngs(fr, missed, obj_fail); !wr) return wr;
    return {};
  }

  // Every seed's frames.
  Result<void> seeds(const sim::SimSpec& spec0) {
    const long total = static_cast<long>(opt.seeds.size()) * opt.frames;
    for (auto seed : opt.seeds) {
      auto spec = spec0;
      spec.seed = seed;
      auto simr = sim::Simulator::load(spec, opt.sim_yaml, opt.width, opt.height);
      if (!simr) return Unexpected<Error>{simr.error()};
      std::vector<std::uint8_t> buf[2];
      for (auto& b : buf) b.assign(simr->frame_bytes(), 0);
      for (int f = 0; f < opt.frames; ++f) {
        if (auto r = frame(*simr, buf, seed, f); !r) return r;
        if (opt.progress && (rep.frames % 100 == 0 || rep.frames == total))
          std::fprintf(stderr, "\revaluating: %ld/%ld frames", rep.frames, total);
      }
    }
    if (opt.progress) std::fprintf(stderr, "\n");
    return {};
  }
};

}  // namespace

Result<Report> run(const Options& opt) {
  auto spec0 = sim::load_sim(opt.sim_yaml);
  if (!spec0) return Unexpected<Error>{spec0.error()};
  if (opt.effects) spec0->effects = *opt.effects;
  if (opt.noise_sigma >= 0) spec0->effects.noise_sigma = opt.noise_sigma;
  if (opt.robots >= 0) spec0->robots = opt.robots;
  auto robot = make_robot(opt, *spec0);
  if (!robot) return Unexpected<Error>{robot.error()};
  Evaluation ev{opt, *robot, {}};
  Report& rep = ev.rep;
  rep.width = opt.width;
  rep.height = opt.height;
  rep.warnings = robot->assets->warnings;
  for (auto n : kObjNames) rep.objects.push_back(Report::Object{n, {}, {}, {}});
  rep.obstacles[0].cost_min = rep.obstacles[1].cost_min = ~0u;
  if (!opt.png_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(opt.png_dir, ec);
    if (ec) return fail(Errc::io, "cannot create " + opt.png_dir + ": " + ec.message());
  }
  if (opt.show) ev.window = DebugWindow::open_if_display("reflex vision (front)");
  if (auto r = ev.seeds(*spec0); !r) return Unexpected<Error>{r.error()};
  for (int c = 0; c < 2; ++c) {
    finish(rep.ball[c], rep.frames, ev.err[c], ev.err_n[c], ev.pixels[c]);
    finish(rep.naive[c], rep.frames, ev.nerr[c], ev.nerr_n[c], 0);
    rep.ball[c].median_ratio = median(ev.first_ratio[c]);
    rep.obstacles[c].false_sectors_per_frame = rep.frames ? static_cast<double>(ev.false_sectors[c]) / static_cast<double>(rep.frames) : 0;
  }
  return rep;
}

namespace {
std::string pct(const Rate& x) {
  char b[32];
  std::snprintf(b, sizeof b, "%6.2f%%", 100 * x.rate());
  return b;
}
}  // namespace

std::string to_table(const Report& r) {
  std::string s;
  char b[256];
  auto row = [&](const char* what, const Rate& x) {
    std::snprintf(b, sizeof b, "  %-46s %s  (%ld / %ld)\n", what, pct(x).c_str(), x.hit, x.n);
    s += b;
  };
  std::snprintf(b, sizeof b, "vision vs ground truth: %ld frames at %dx%d (the robot's pipeline; naive = OpenCV)\n", r.frames,
                r.width, r.height);
  s += b;
  for (const auto& w : r.warnings) s += "  warning: " + w + "\n";
  for (int c = 0; c < 2; ++c) {
    const auto& B = r.ball[c];
    const auto& N = r.naive[c];
    s += c == 0 ? "ball (front)                                   reflex     naive\n"
                : "ball (omni)                                    reflex     naive\n";
    auto pair = [&](const char* what, const Rate& a, const Rate& n) {
      std::snprintf(b, sizeof b, "  %-42s %s   %s   (n %ld)\n", what, pct(a).c_str(), pct(n).c_str(), a.n);
      s += b;
    };
    pair("found at the right place when visible", B.found, N.found);
    pair("  of balls nearer than 3 m", B.found_near, N.found_near);
    pair("  of balls 3 to 6 m away", B.found_mid, N.found_mid);
    pair("  of balls farther than 6 m", B.found_far, N.found_far);
    pair("nothing reported when absent", B.silent_absent, N.silent_absent);
    pair("detections in the wrong place", B.wrong_place, N.wrong_place);
    std::snprintf(b, sizeof b, "  %-42s %6.2f px  %6.2f px (max %.1f / %.1f)\n", "error when found", B.mean_error_px,
                  N.mean_error_px, B.max_error_px, N.max_error_px);
    s += b;
    std::snprintf(b, sizeof b, "  %-42s %6.1f us  %6.1f us (max %.0f / %.0f)\n", "CPU time per frame", B.mean_us, N.mean_us, B.max_us,
                  N.max_us);
    s += b;
    if (N.found.n + N.silent_absent.n > 0) {
      std::snprintf(b, sizeof b, "  %-42s %5.1fx\n", "typical frame vs naive (median, one run)", B.median_ratio);
      s += b;
      std::snprintf(b, sizeof b, "  %-42s %5.1fx, slower on %ld frames\n", "slowest frame vs naive (best of 3 runs)", B.slowest_ratio,
                    B.slower_frames);
      s += b;
    }
    row("ground error <= 10% of distance (reflex)", B.ground_ok);
    std::snprintf(b, sizeof b, "  %-46s %.0f mean, %.0f max, cap hit %ld\n", "pixels visited (reflex)", B.mean_pixels, B.max_pixels,
                  B.budget_hits);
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
    row("sector hits on a robot, goal or post", O.hits_true);
    row("nothing in range: no sector hit", O.frames_clear);
    std::snprintf(b, sizeof b, "  %-46s %.3f\n", "false sector hits per frame", O.false_sectors_per_frame);
    s += b;
    std::snprintf(b, sizeof b, "  %-46s %u .. %u\n", "pixels read per scan (min .. max)", O.cost_min, O.cost_max);
    s += b;
  }
  s += "field lines (omni)\n";
  row("line points within 0.1 m of a line", r.lines.points_on_lines);
  row("straight/curved agrees with the line type", r.lines.kind_agrees);
  row("KGoal: reported line is the goal line", r.lines.kgoal_on_goal_line);
  row("KGoal: found when goal line and goal seen", r.lines.kgoal_found_near);
  return s;
}

namespace {
nlohmann::json rate(const Rate& x) { return nlohmann::json{{"n", x.n}, {"hit", x.hit}, {"rate", x.rate()}}; }
nlohmann::json ball_json(const BallScore& B) {
  return {{"found", rate(B.found)},           {"found_near", rate(B.found_near)},      {"found_mid", rate(B.found_mid)},
          {"found_far", rate(B.found_far)},   {"silent_absent", rate(B.silent_absent)}, {"wrong_place", rate(B.wrong_place)},
          {"ground_ok", rate(B.ground_ok)},   {"mean_error_px", B.mean_error_px},      {"max_error_px", B.max_error_px},
          {"mean_us", B.mean_us},             {"max_us", B.max_us},                    {"mean_pixels", B.mean_pixels},
          {"max_pixels", B.max_pixels},       {"budget_hits", B.budget_hits},          {"slowest_ratio", B.slowest_ratio},
          {"slower_frames", B.slower_frames}, {"median_ratio", B.median_ratio}};
}
nlohmann::json report_json(const Report& r) {
  using nlohmann::json;
  json j;
  j["frames"] = r.frames;
  j["width"] = r.width;
  j["height"] = r.height;
  j["warnings"] = r.warnings;
  for (int c = 0; c < 2; ++c) {
    const char* cam = c == 0 ? "front" : "omni";
    j["ball"][cam] = ball_json(r.ball[c]);
    j["naive"][cam] = ball_json(r.naive[c]);
    const auto& O = r.obstacles[c];
    j["obstacles"][cam] = {{"robots_detected", rate(O.robots_detected)}, {"distance_ok", rate(O.distance_ok)},
                           {"hits_true", rate(O.hits_true)},             {"frames_clear", rate(O.frames_clear)},
                           {"false_sectors_per_frame", O.false_sectors_per_frame},
                           {"cost_min", O.cost_min},                     {"cost_max", O.cost_max}};
  }
  for (const auto& o : r.objects)
    j["objects"][o.name] = {{"found_when_visible", rate(o.found_when_visible)}, {"position_ok", rate(o.position_ok)},
                            {"silent_when_absent", rate(o.silent_when_absent)}};
  j["lines"] = {{"points_on_lines", rate(r.lines.points_on_lines)},
                {"kind_agrees", rate(r.lines.kind_agrees)},
                {"frames_with_lines", r.lines.frames_with_lines},
                {"kgoal_on_goal_line", rate(r.lines.kgoal_on_goal_line)},
                {"kgoal_found_near", rate(r.lines.kgoal_found_near)}};
  return j;
}
}  // namespace

std::string to_json(const Report& r) { return report_json(r).dump(2); }

std::vector<std::pair<std::string, sim::EffectsSpec>> sweep_configs(const sim::EffectsSpec& real) {
  std::vector<std::pair<std::string, sim::EffectsSpec>> v;
  sim::EffectsSpec clean;  // every effect off
  v.emplace_back("clean", clean);
  auto one = [&](const char* name, auto set) {
    sim::EffectsSpec e = clean;
    e.noise_sigma = 2;
    set(e);
    v.emplace_back(name, e);
  };
  one("noise 2 only", [](sim::EffectsSpec&) {});
  one("+ ball shading", [&](sim::EffectsSpec& e) { e.ball_shading = real.ball_shading; });
  one("+ highlights", [&](sim::EffectsSpec& e) { e.specular = real.specular; });
  one("+ ball texture", [&](sim::EffectsSpec& e) { e.ball_texture = real.ball_texture; });
  one("+ soft shadows", [&](sim::EffectsSpec& e) { e.shadows = real.shadows; });
  one("+ carpet variation", [&](sim::EffectsSpec& e) { e.carpet_variation = real.carpet_variation; });
  one("+ white balance", [&](sim::EffectsSpec& e) { e.white_balance_shift = real.white_balance_shift; });
  one("+ exposure / gradient", [&](sim::EffectsSpec& e) {
    e.exposure = real.exposure;
    e.illumination_gradient = real.illumination_gradient;
    e.vignetting = real.vignetting;
  });
  one("+ motion blur", [&](sim::EffectsSpec& e) {
    e.motion_blur = real.motion_blur;
    e.exposure_ms = real.exposure_ms;  // the blur integrates over the realistic exposure, not the default
  });
  one("+ chroma specks", [&](sim::EffectsSpec& e) { e.chroma_specks = real.chroma_specks; });
  one("+ own robot", [&](sim::EffectsSpec& e) { e.self_body = real.self_body; });
  one("+ clutter", [&](sim::EffectsSpec& e) { e.clutter = real.clutter; });
  for (double sigma : {0.0, 4.0, 8.0, 12.0, 16.0}) {
    sim::EffectsSpec e = real;
    e.noise_sigma = sigma;
    char n[48];
    std::snprintf(n, sizeof n, "all, noise %.0f", sigma);
    v.emplace_back(n, e);
  }
  {
    sim::EffectsSpec e = real;
    e.noise_sigma = 16;
    e.chroma_specks = 2 * real.chroma_specks;
    e.motion_blur = 2 * real.motion_blur;
    v.emplace_back("all x2 specks, blur, noise 16", e);
  }
  {
    sim::EffectsSpec e = real;
    e.colour_range = capture::ColourRange::full;
    v.emplace_back("all, full-range frames", e);
  }
  return v;
}

Result<std::vector<SweepRow>> run_sweep(const Options& base, const std::vector<std::pair<int, int>>& sizes) {
  auto spec = sim::load_sim(base.sim_yaml);
  if (!spec) return Unexpected<Error>{spec.error()};
  std::vector<SweepRow> rows;
  for (const auto& [name, fx] : sweep_configs(spec->effects))
    for (const auto& [w, h] : sizes) {
      if (name.find(base.sweep_rows) == std::string::npos) continue;
      Options o = base;
      o.effects = fx;
      o.noise_sigma = -1;
      o.width = w;
      o.height = h;
      o.png_dir.clear();
      o.show = false;
      if (base.progress) std::fprintf(stderr, "sweep: %s at %dx%d\n", name.c_str(), w, h);
      o.progress = false;
      auto r = run(o);
      if (!r) return Unexpected<Error>{r.error()};
      rows.push_back(SweepRow{name, w, h, std::move(*r)});
    }
  return rows;
}

std::string sweep_table(const std::vector<SweepRow>& rows) {
  std::string s =
      "ball found at the right place (visible) / false balls (ball-free frames)\n"
      "                               size     front reflex  naive  | omni reflex  naive\n";
  char b[256];
  for (const auto& r : rows) {
    const auto& R = r.report;
    auto cell = [&](const BallScore& x) {
      char c[32];
      std::snprintf(c, sizeof c, "%5.1f/%4.1f", 100 * x.found.rate(), 100 * (1 - x.silent_absent.rate()));
      return std::string(c);
    };
    std::snprintf(b, sizeof b, "  %-28.28s %4dx%-4d %s %s | %s %s\n", r.name.c_str(), r.width, r.height,
                  cell(R.ball[0]).c_str(), cell(R.naive[0]).c_str(), cell(R.ball[1]).c_str(), cell(R.naive[1]).c_str());
    s += b;
  }
  double slowest[2] = {1e300, 1e300};
  long slower[2] = {0, 0}, frames = 0;
  bool timed = false;
  for (const auto& r : rows)
    for (int c = 0; c < 2; ++c) {
      const auto& B = r.report.ball[c];
      if (r.report.naive[c].found.n + r.report.naive[c].silent_absent.n == 0) continue;
      slowest[c] = std::min(slowest[c], B.slowest_ratio);
      slower[c] += B.slower_frames;
      frames += c == 0 ? r.report.frames : 0;
      timed = true;
    }
  if (timed) {
    std::snprintf(b, sizeof b, "slowest frame vs naive (CPU time, naive/reflex, fastest of 3 runs each): front %.1fx, omni %.1fx;\n"
                  "reflex slower on %ld + %ld of %ld frames\n",
                  slowest[0], slowest[1], slower[0], slower[1], frames);
    s += b;
  }
  return s;
}

std::string sweep_obstacle_table(const std::vector<SweepRow>& rows) {
  std::string s =
      "obstacle scans (self mask on): robots detected / sector hits on an object / frames with\n"
      "nothing in range and no hit (%; '-': no such case in the row)\n"
      "                               size     front               | omni\n";
  auto pct = [](const Rate& r) {
    char c[16];
    if (r.n == 0) return std::string("    -");
    std::snprintf(c, sizeof c, "%5.1f", 100 * r.rate());
    return std::string(c);
  };
  char b[256];
  for (const auto& r : rows) {
    const auto& O = r.report.obstacles;
    std::snprintf(b, sizeof b, "  %-28.28s %4dx%-4d %s %s %s   | %s %s %s\n", r.name.c_str(), r.width, r.height,
                  pct(O[0].robots_detected).c_str(), pct(O[0].hits_true).c_str(), pct(O[0].frames_clear).c_str(),
                  pct(O[1].robots_detected).c_str(), pct(O[1].hits_true).c_str(), pct(O[1].frames_clear).c_str());
    s += b;
  }
  return s;
}

std::string sweep_json(const std::vector<SweepRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& r : rows) j.push_back({{"name", r.name}, {"width", r.width}, {"height", r.height}, {"report", report_json(r.report)}});
  return j.dump(2);
}

}  // namespace reflex::vision::eval
