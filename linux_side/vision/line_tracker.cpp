// Field-line points on radial scans, Hough grouping into straight lines, KGoal selection.
#include "linux_side/vision/line_tracker.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::vision {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint8_t kArc = 0xfe;  // temporary line id: points of a curved cluster
}

bool line_params_for(std::string_view kind, LineParams& p) {
  p = LineParams{};
  p.kind = std::string(kind);
  if (kind == "lines_omni") return true;
  if (kind == "kgoal_omni") {
    p.goal_line = true;
    return true;
  }
  return false;
}

Result<std::unique_ptr<LineTracker>> LineTracker::create(const LineParams& p, int w, int h, const ColourTable& table,
                                                         const GroundModel* geo) {
  const std::string who = "tracker " + p.kind + ": ";
  if (w <= 0 || h <= 0 || w % 2 || w > 4096 || h > 4096) return fail(Errc::invalid_argument, who + "bad frame size");
  if (p.rays < 4 || p.rays > 1024) return fail(Errc::invalid_argument, who + "rays must be in [4, 1024]");
  if (!(p.r_min >= 0 && p.r_min < p.r_max)) return fail(Errc::invalid_argument, who + "need 0 <= r_min < r_max");
  if (p.min_width_px < 1 || p.max_width_px < p.min_width_px) return fail(Errc::invalid_argument, who + "need 1 <= min_width_px <= max_width_px");
  std::unique_ptr<LineTracker> t(new LineTracker(p, w, h, table));
  t->metric_ = geo != nullptr;
  const double cx = static_cast<double>(p.centre_u) * (w - 1), cy = static_cast<double>(p.centre_v) * (h - 1);
  const double r0 = static_cast<double>(p.r_min) * h, r1 = static_cast<double>(p.r_max) * h;
  const int len = static_cast<int>(std::floor(r1 - r0)) + 1;
  float rho_max = 0;
  for (int r = 0; r < p.rays; ++r) {
    t->ray_start_.push_back(static_cast<std::uint32_t>(t->pts_.size()));
    const double a = 2 * kPi * (r + 0.5) / p.rays;
    const double dx = std::sin(a), dy = -std::cos(a);
    int lx = -1, ly = -1;
    for (int k = 0; k < len; ++k) {
      const double rr = r0 + k;
      const int x = static_cast<int>(std::lround(cx + dx * rr)), y = static_cast<int>(std::lround(cy + dy * rr));
      if (x < 0 || x >= w || y < 0 || y >= h || (x == lx && y == ly)) continue;
      lx = x;
      ly = y;
      Point pt{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<float>((x - cx) / 100.0),
               static_cast<float>((y - cy) / 100.0)};
      if (geo) {
        GroundPos g;
        if (!geo->to_ground(static_cast<float>(x), static_cast<float>(y), 0.f, g)) continue;
        pt.gx = g.x;
        pt.gy = g.y;
      }
      rho_max = std::max(rho_max, std::hypot(pt.gx, pt.gy));
      t->pts_.push_back(pt);
    }
  }
  t->ray_start_.push_back(static_cast<std::uint32_t>(t->pts_.size()));
  t->rho_max_ = std::max(rho_max, 1e-3f) * 1.01f;
  t->acc_.assign(static_cast<std::size_t>(kAngles) * kRhos, 0);
  for (int i = 0; i < kAngles; ++i) {
    t->cos_.push_back(static_cast<float>(std::cos(kPi * i / kAngles)));
    t->sin_.push_back(static_cast<float>(std::sin(kPi * i / kAngles)));
  }
  return t;
}

void LineTracker::scan_ray(const ImageView& f, int r, LineSet& ls, std::uint32_t& reads) noexcept {
  const ClassMask field = bit(ColourClass::field), line = bit(ColourClass::line);
  const ClassMask goal = static_cast<ClassMask>(bit(ColourClass::blue) | bit(ColourClass::yellow));
  const Point* b = pts_.data() + ray_start_[static_cast<std::size_t>(r)];
  const Point* e = pts_.data() + ray_start_[static_cast<std::size_t>(r) + 1];
  const std::uint16_t first_on_ray = ls.n_points;
  // Indices along the ray; a gap of up to kGap unclassified pixels (blended chroma at colour
  // edges) may separate field and line.
  constexpr std::ptrdiff_t kGap = 3;
  std::ptrdiff_t last_field = -100, run_start = -1, run_end = -100, field_before = -100;
  std::ptrdiff_t goal_at = -1;
  for (const Point* p = b; p != e; ++p) {
    const std::ptrdiff_t k = p - b;
    const std::uint8_t* pair = f.row(p->y) + (static_cast<std::size_t>(p->x) >> 1) * 4;
    const ClassMask m = static_cast<ClassMask>(table_->y(pair[(p->x & 1) * 2]) & table_->uv(pair[1], pair[3]));
    if ((m & goal) && goal_at < 0) goal_at = k;
    if (m & line) {
      if (run_start < 0 || k - run_end > kGap) {
        run_start = k;
        field_before = last_field;
      }
      run_end = k;
    } else if (m & field) {
      if (run_start >= 0 && k - run_end <= kGap && run_start - field_before <= kGap) {
        const auto width = run_end - run_start + 1;
        if (width >= params_.min_width_px && width <= params_.max_width_px && ls.n_points < kMaxLinePoints) {
          const Point* mid = b + (run_start + run_end) / 2;
          auto& lp = ls.points[ls.n_points];
          lp = LinePoint{};
          lp.u = mid->x;
          lp.v = mid->y;
          lp.ground = GroundPos{mid->gx, mid->gy};
          goal_beyond_[ls.n_points] = false;
          ++ls.n_points;
        }
      }
      run_start = -1;
      last_field = k;
    }
  }
  reads += static_cast<std::uint32_t>(e - b);
  // Goal colour further out on the same ray than a line point: that point may be on the goal line.
  if (goal_at >= 0) {
    for (std::uint16_t i = first_on_ray; i < ls.n_points; ++i) {
      const auto& lp = ls.points[i];
      const double dr = std::hypot(lp.u - b->x, lp.v - b->y);
      goal_beyond_[i] = dr < static_cast<double>(goal_at) + 0.5;
    }
  }
}

void LineTracker::vote(const LineSet& ls, float rbin) noexcept {
  std::fill(acc_.begin(), acc_.end(), std::uint16_t{0});
  for (std::uint16_t i = 0; i < ls.n_points; ++i) {
    if (ls.points[i].line_id != 0xff) continue;
    const auto g = ls.points[i].ground;
    for (int a = 0; a < kAngles; ++a) {
      const float rho = g.x * cos_[static_cast<std::size_t>(a)] + g.y * sin_[static_cast<std::size_t>(a)];
      const int bin = std::clamp(static_cast<int>((rho + rho_max_) / rbin), 0, kRhos - 1);
      ++acc_[static_cast<std::size_t>(a * kRhos + bin)];
    }
  }
}

bool LineTracker::bent(const LineSet& ls, int li, float c, float s, float rho) const noexcept {
  // Curvature test: fit the offsets e(t) = c0 + c1 t + c2 t^2 along the line; an arc of radius R
  // has c2 ~ 1/(2R). The centre circle (R = 2 m) and corner arcs look locally straight to the
  // Hough vote, this tells them apart. Normal equations solved by Cramer's rule.
  double S[5] = {0, 0, 0, 0, 0}, T[3] = {0, 0, 0};
  double tmin = 1e9, tmax = -1e9;
  for (std::uint16_t i = 0; i < ls.n_points; ++i) {
    const auto& lp = ls.points[i];
    if (lp.line_id != li) continue;
    const double tt = -lp.ground.x * s + lp.ground.y * c;
    const double e = lp.ground.x * c + lp.ground.y * s - rho;
    double tp = 1;
    for (int k = 0; k < 5; ++k) { S[k] += tp; if (k < 3) T[k] += e * tp; tp *= tt; }
    tmin = std::min(tmin, tt);
    tmax = std::max(tmax, tt);
  }
  auto det3 = [](double a00, double a01, double a02, double a10, double a11, double a12, double a20, double a21, double a22) {
    return a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20) + a02 * (a10 * a21 - a11 * a20);
  };
  const double D = det3(S[0], S[1], S[2], S[1], S[2], S[3], S[2], S[3], S[4]);
  const double span = tmax - tmin;
  if (!(metric_ && span > 0.3 && std::fabs(D) > 1e-12)) return false;
  const double c2 = det3(S[0], S[1], T[0], S[1], S[2], T[1], S[2], S[3], T[2]) / D;
  return std::fabs(c2) > params_.max_straight_curvature / 2;
}

int LineTracker::find_lines(LineSet& ls) noexcept {
  // 2. Straight lines: repeated Hough peaks over the points not yet on a line.
  const float rbin = 2 * rho_max_ / kRhos;
  const float tol = metric_ ? params_.tolerance : params_.tolerance;  // image coordinates are px/100
  int li = 0;
  for (int iter = 0; iter < 2 * kMaxFieldLines && li < kMaxFieldLines; ++iter) {
    vote(ls, rbin);
    const auto it = std::max_element(acc_.begin(), acc_.end());
    if (*it < params_.min_votes) break;
    const int best = static_cast<int>(it - acc_.begin());
    const int a = best / kRhos;
    const float c = cos_[static_cast<std::size_t>(a)], s = sin_[static_cast<std::size_t>(a)];
    const float rho0 = -rho_max_ + (static_cast<float>(best % kRhos) + 0.5f) * rbin;
    // Points within tolerance (widened to the bin) join the line; rho is refined as their mean.
    double sum = 0;
    int n = 0;
    for (std::uint16_t i = 0; i < ls.n_points; ++i) {
      auto& lp = ls.points[i];
      if (lp.line_id != 0xff) continue;
      const float rho = lp.ground.x * c + lp.ground.y * s;
      if (std::fabs(rho - rho0) <= std::max(tol, rbin)) {
        lp.line_id = static_cast<std::uint8_t>(li);
        lp.kind = LineKind::straight;
        sum += rho;
        ++n;
      }
    }
    if (n < params_.min_votes) {  // the peak's neighbourhood was thinner than the bin: undo, stop
      for (std::uint16_t i = 0; i < ls.n_points; ++i)
        if (ls.points[i].line_id == li) { ls.points[i].line_id = 0xff; ls.points[i].kind = LineKind::unclassified; }
      break;
    }
    float rho = static_cast<float>(sum / n);
    if (bent(ls, li, c, s, rho)) {
      for (std::uint16_t i = 0; i < ls.n_points; ++i)
        if (ls.points[i].line_id == li) { ls.points[i].line_id = kArc; ls.points[i].kind = LineKind::curved; }
      continue;
    }
    float ang = static_cast<float>(kPi * a / kAngles);
    if (rho < 0) { rho = -rho; ang += static_cast<float>(kPi); }
    ls.lines[static_cast<std::size_t>(li)] = FieldLine{ang, rho, static_cast<std::uint16_t>(n), 0};
    ls.n_lines = static_cast<std::uint16_t>(li + 1);
    ++li;
  }
  return li;
}

int LineTracker::settle_rest(LineSet& ls) const noexcept {
  for (std::uint16_t i = 0; i < ls.n_points; ++i)
    if (ls.points[i].line_id == kArc) ls.points[i].line_id = 0xff;
  int rest = 0;
  for (std::uint16_t i = 0; i < ls.n_points; ++i) rest += ls.points[i].line_id == 0xff && ls.points[i].kind != LineKind::curved;
  if (rest >= params_.min_votes)
    for (std::uint16_t i = 0; i < ls.n_points; ++i)
      if (ls.points[i].line_id == 0xff) ls.points[i].kind = LineKind::curved;
  rest = 0;
  for (std::uint16_t i = 0; i < ls.n_points; ++i) rest += ls.points[i].line_id == 0xff;
  return rest;
}

void LineTracker::select_kgoal(const LineSet& ls, TrackOutput& out) const noexcept {
  // 3. KGoal: the straight line with the most points that see goal colour beyond them.
  int best_line = -1;
  int best_votes = 0;
  for (int gl = 0; gl < ls.n_lines; ++gl) {
    int votes = 0;
    for (std::uint16_t i = 0; i < ls.n_points; ++i) votes += ls.points[i].line_id == gl && goal_beyond_[i];
    if (votes > best_votes && 2 * votes >= ls.lines[static_cast<std::size_t>(gl)].points) { best_votes = votes; best_line = gl; }
  }
  if (best_line < 0 || best_votes < std::max(2, params_.min_votes / 2)) {
    ++out.state.misses;
    out.state.known = false;
    return;
  }
  const auto& L = ls.lines[static_cast<std::size_t>(best_line)];
  auto& o = out.object;
  o.found = true;
  o.ground = GroundPos{L.distance_m * std::cos(L.angle_rad), L.distance_m * std::sin(L.angle_rad)};
  o.on_ground = metric_;
  o.distance_m = L.distance_m;
  o.area = L.points;
  o.confidence = static_cast<float>(best_votes) / L.points;
  float bestd = 1e30f;
  for (std::uint16_t i = 0; i < ls.n_points; ++i) {
    if (ls.points[i].line_id != best_line) continue;
    const float d = std::hypot(ls.points[i].ground.x - o.ground.x, ls.points[i].ground.y - o.ground.y);
    if (d < bestd) { bestd = d; o.u = ls.points[i].u; o.v = ls.points[i].v; }
  }
  out.state.known = true;
  out.state.u = o.u;
  out.state.v = o.v;
  out.state.misses = 0;
}

TrackError LineTracker::track(const ImageView& f, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept {
  out.object = ObjectResult{};
  out.object.frame = info;
  out.obstacles.n_sectors = 0;
  out.state = in;
  out.state.last_sequence = info.sequence;
  LineSet& ls = out.lines;
  ls.n_points = ls.n_lines = 0;
  if (const auto e = check_frame(f, w_, h_); e != TrackError::ok) return e;
  std::uint32_t reads = 0;
  // 1. Line points: field, then a run of line pixels of plausible width, then field again.
  for (int r = 0; r < params_.rays; ++r) scan_ray(f, r, ls, reads);
  find_lines(ls);
  const int rest = settle_rest(ls);
  out.object.pixels_visited = reads;
  if (!params_.goal_line) {
    out.object.found = ls.n_lines > 0;
    out.object.area = ls.n_points;
    out.object.confidence = ls.n_points ? static_cast<float>(ls.n_points - rest) / ls.n_points : 0.f;
    return TrackError::ok;
  }
  select_kgoal(ls, out);
  return TrackError::ok;
}

}  // namespace reflex::vision
