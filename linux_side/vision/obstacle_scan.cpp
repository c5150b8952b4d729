// Obstacle scan: precomputed radial lines, constant-cost evaluation.
#include "linux_side/vision/obstacle_scan.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::vision {

bool scan_params_for(std::string_view kind, ScanParams& p) {
  p = ScanParams{};
  p.kind = std::string(kind);
  if (kind == "obstacles_front") {
    // Fan from the bottom centre over the lower image (the floor in front of the robot).
    p.centre_u = 0.5f;
    p.centre_v = 1.0f;
    p.r_min = 0.05f;
    p.r_max = 0.95f;
    p.angle_from_deg = -80.f;
    p.angle_to_deg = 80.f;
    p.rays = 48;
    p.sectors = 12;
    p.max_distance_m = 3.0f;
    return true;
  }
  if (kind == "obstacles_omni") {
    // Ring around the image centre: inside r_min the robot's own body, outside r_max no floor.
    p.centre_u = 0.5f;
    p.centre_v = 0.5f;
    p.r_min = 0.08f;
    p.r_max = 0.48f;
    p.angle_from_deg = -180.f;
    p.angle_to_deg = 180.f;
    p.rays = 64;
    p.sectors = 16;
    return true;
  }
  return false;
}

Result<std::unique_ptr<ObstacleScan>> ObstacleScan::create(const ScanParams& p, int w, int h, const ColourTable& table,
                                                           const GroundModel* geo, std::span<const std::uint8_t> mask) {
  const std::string who = "scan " + p.kind + ": ";
  if (w <= 0 || h <= 0 || w % 2 || w > 4096 || h > 4096) return fail(Errc::invalid_argument, who + "bad frame size");
  if (p.sectors < 1 || p.sectors > kMaxSectors)
    return fail(Errc::invalid_argument, who + "sectors " + std::to_string(p.sectors) + " must be in [1, " + std::to_string(kMaxSectors) + "]");
  if (p.rays < p.sectors || p.rays % p.sectors)
    return fail(Errc::invalid_argument, who + "rays " + std::to_string(p.rays) + " must be a multiple of sectors " + std::to_string(p.sectors));
  if (!(p.r_min >= 0 && p.r_min < p.r_max)) return fail(Errc::invalid_argument, who + "need 0 <= r_min < r_max");
  if (!(p.angle_from_deg < p.angle_to_deg) || p.angle_to_deg - p.angle_from_deg > 360.f)
    return fail(Errc::invalid_argument, who + "need angle_from < angle_to, span <= 360");
  if (!(p.min_run >= 0 && p.min_run < 0.5f)) return fail(Errc::invalid_argument, who + "min_run must be a fraction of the height in [0, 0.5)");
  if (!(p.max_distance_m >= 0)) return fail(Errc::invalid_argument, who + "max_distance_m must be >= 0");
  if (!(p.mask_margin >= 0 && p.mask_margin < 0.1f)) return fail(Errc::invalid_argument, who + "mask_margin must be a fraction of the height in [0, 0.1)");
  if (!mask.empty() && mask.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
    return fail(Errc::size_mismatch, who + "self mask has " + std::to_string(mask.size()) + " pixels, frames " + std::to_string(w * h));
  if (!(p.free_margin_y >= 0 && p.free_margin_m >= 0 && p.free_margin_p_deg >= 0 && p.free_margin_p_deg < 90))
    return fail(Errc::invalid_argument, who + "free_margin must be >= 0 (and the phase margin < 90 degrees)");
  std::unique_ptr<ObstacleScan> s(new ObstacleScan(p, w, h, table));
  s->min_run_px_ = std::max(2, static_cast<int>(std::lround(p.min_run * static_cast<float>(h))));
  if (p.rule == ScanParams::Rule::classes) {
    for (int m = 0; m < 256; ++m) s->obstacle_[static_cast<std::size_t>(m)] = (m & p.obstacle_classes) != 0;
  } else {
    s->build_free_table(table);
  }
  const double r0 = static_cast<double>(p.r_min) * h, r1 = static_cast<double>(p.r_max) * h;
  const int len = static_cast<int>(std::floor(r1 - r0)) + 1;
  const int width_px = p.min_width > 0 ? std::max(1, static_cast<int>(std::lround(p.min_width * static_cast<float>(h)))) : 0;
  s->bound_ = static_cast<std::uint32_t>(p.rays * len * (width_px > 0 ? 2 : 1));
  s->metric_ = geo != nullptr;
  const RayGeometry g{static_cast<double>(p.centre_u) * (w - 1), static_cast<double>(p.centre_v) * (h - 1), r0, len, width_px,
                      p.mask_margin > 0 ? std::max(1, static_cast<int>(std::lround(p.mask_margin * static_cast<float>(h)))) : 0};
  for (int r = 0; r < p.rays; ++r) s->build_ray(r, g, geo, mask);
  s->ray_start_.push_back(static_cast<std::uint32_t>(s->pts_.size()));
  s->reads_ = static_cast<std::uint32_t>(s->pts_.size() * (width_px > 0 ? 2 : 1));
  return s;
}

// Our own robot within `margin` pixels of (x, y) (the mask's rim blends body and carpet).
static bool masked(std::span<const std::uint8_t> mask, int w, int h, int x, int y, int margin) {
  if (mask.empty()) return false;
  for (int yy = std::max(0, y - margin); yy <= std::min(h - 1, y + margin); ++yy)
    for (int xx = std::max(0, x - margin); xx <= std::min(w - 1, x + margin); ++xx)
      if (mask[static_cast<std::size_t>(yy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(xx)]) return true;
  return false;
}

// Ray r's points, near to far: in the image, not masked, on the floor (with geometry). Beyond
// max_distance_m the ray goes on for one run's length, so an obstacle whose foot is just inside
// the range is as long as any other; no run starts there.
void ObstacleScan::build_ray(int r, const RayGeometry& g, const GroundModel* geo, std::span<const std::uint8_t> mask) {
  const ScanParams& p = params_;
  ray_start_.push_back(static_cast<std::uint32_t>(pts_.size()));
  // Ray angles at the centres of equal slices (a full circle does not repeat its end).
  const double a_deg = p.angle_from_deg + (p.angle_to_deg - p.angle_from_deg) * (r + 0.5) / p.rays;
  const double a = a_deg * 3.14159265358979323846 / 180.0;
  const double dx = std::sin(a), dy = -std::cos(a);
  int lx = -1, ly = -1, beyond = 0;
  bool gap = false;
  for (int k = 0; k < g.len && beyond < min_run_px_; ++k) {
    const double rr = g.r0 + k;
    const int x = static_cast<int>(std::lround(g.cx + dx * rr)), y = static_cast<int>(std::lround(g.cy + dy * rr));
    if (x < 0 || x >= w_ || y < 0 || y >= h_ || (x == lx && y == ly)) continue;
    lx = x;
    ly = y;
    if (masked(mask, w_, h_, x, y, g.mask_margin)) {
      gap = true;  // our own robot: never an obstacle, and no run continues across it
      continue;
    }
    // The width partner: width_px to the ray's left (across it), if in the image and not us.
    int wx = static_cast<int>(std::lround(g.cx + dx * rr - dy * g.width_px)), wy = static_cast<int>(std::lround(g.cy + dy * rr + dx * g.width_px));
    if (g.width_px == 0 || wx < 0 || wx >= w_ || wy < 0 || wy >= h_ || masked(mask, w_, h_, wx, wy, g.mask_margin)) wx = x, wy = y;
    Point pt{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint16_t>(wx), static_cast<std::uint16_t>(wy),
             static_cast<std::uint8_t>(gap ? 1 : 0), 0, static_cast<float>(rr), static_cast<float>(a)};
    if (geo) {
      GroundPos gp;
      if (!geo->to_ground(static_cast<float>(x), static_cast<float>(y), 0.f, gp)) continue;  // not floor: not scanned
      pt.dist = std::sqrt(gp.x * gp.x + gp.y * gp.y);
      pt.bearing = std::atan2(gp.y, gp.x);
      if (p.max_distance_m > 0 && pt.dist > p.max_distance_m) pt.beyond = 1, ++beyond;
    }
    gap = false;
    pts_.push_back(pt);
  }
}

// The free classes' regions, each widened by the margin, in a table of their own: a point is an
// obstacle when its mean colour is in none of them. The table's class slots only say "free": a
// grey class (calibrated modulus from within half the margin of 0: the white lines) also gets
// every phase up to the margin (a second slot), because the phase of a nearly grey colour is
// noise — a white line under a colour cast the calibration did not see is still a line.
void ObstacleScan::build_free_table(const ColourTable& t) {
  ClassMask free = params_.free_classes;
  if (free & bit(ColourClass::ball)) free = static_cast<ClassMask>((free & ~bit(ColourClass::ball)) | bit(t.ball_class()));
  free_.set_ranges(t.calibration_range(), t.frame_range());
  int slot = 0;
  for (int c = 0; c < kColourClassCount && slot < kColourClassCount; ++c) {
    const YmpRange* r = (free & bit(static_cast<ColourClass>(c))) ? t.region(static_cast<ColourClass>(c)) : nullptr;
    if (!r) continue;
    YmpRange g = *r;
    g.y_min -= params_.free_margin_y, g.y_max += params_.free_margin_y;
    // Never below half the calibrated modulus: a grey robot under chroma noise is not the carpet.
    g.m_min = std::max(g.m_min / 2, g.m_min - params_.free_margin_m), g.m_max += params_.free_margin_m;
    const double span = g.p_from <= g.p_to ? g.p_to - g.p_from : g.p_to + 360 - g.p_from;
    if (span + 2 * params_.free_margin_p_deg < 360) {
      g.p_from = std::fmod(g.p_from - params_.free_margin_p_deg + 360, 360.0);
      g.p_to = std::fmod(g.p_to + params_.free_margin_p_deg, 360.0);
    } else {
      g.p_from = 0, g.p_to = 360;
    }
    free_.add(static_cast<ColourClass>(slot++), g);
    if (r->m_min <= params_.free_margin_m / 2 && slot < kColourClassCount) {  // a grey class (the lines)
      YmpRange grey = g;
      grey.m_min = 0, grey.m_max = params_.free_margin_m, grey.p_from = 0, grey.p_to = 360;
      free_.add(static_cast<ColourClass>(slot++), grey);
    }
  }
  for (int m = 0; m < 256; ++m) obstacle_[static_cast<std::size_t>(m)] = m == 0;
  table_ = &free_;
}

TrackError ObstacleScan::track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept {
  out.lines.n_points = out.lines.n_lines = 0;
  out.state = in;
  out.state.last_sequence = info.sequence;
  return scan(frame, info, out.obstacles, out.object);
}

TrackError ObstacleScan::scan(const ImageView& f, const FrameInfo& info, ObstacleScanResult& out, ObjectResult& sum) noexcept {
  sum = ObjectResult{};
  sum.frame = info;
  out.n_sectors = static_cast<std::uint16_t>(params_.sectors);
  out.metric = metric_;
  const int per = params_.rays / params_.sectors;
  const double span = params_.angle_to_deg - params_.angle_from_deg;
  for (int s = 0; s < params_.sectors; ++s) {
    auto& sec = out.sectors[static_cast<std::size_t>(s)];
    sec = ObstacleSector{};
    sec.angle_from_rad = static_cast<float>((params_.angle_from_deg + span * s / params_.sectors) * 3.14159265358979323846 / 180.0);
    sec.angle_to_rad = static_cast<float>((params_.angle_from_deg + span * (s + 1) / params_.sectors) * 3.14159265358979323846 / 180.0);
  }
  if (const auto e = check_frame(f, w_, h_); e != TrackError::ok) return e;
  const int need = min_run_px_;
  float nearest = 1e30f;
  for (int r = 0; r < params_.rays; ++r) {
    const Point* b = ray_begin(r);
    const Point* e = ray_end(r);
    const Point* hit = nullptr;
    int run = 0, missed = 0;
    const Point* run_start = nullptr;
    // Read the whole line even after a hit: constant cost, no scene-dependent branch out.
    for (const Point* p = b; p != e; ++p) {
      // Both the point and its width partner (the same pixel when there is none): every point
      // costs the same two reads, whatever the scene.
      const std::uint8_t* row = f.row(p->y);
      const std::uint8_t* wrow = f.row(p->wy);
      // The mean decides (sensor noise moves single pixels out of the carpet, not the mean of
      // six samples), and both pixels must agree: a point on a line and its partner on the carpet,
      // or on the blended rim of a line running along the ray, have a mean that is neither.
      const bool ob = obstacle_[table_->mean_of_pairs(row + (static_cast<std::size_t>(p->x) >> 1) * 4,
                                                      wrow + (static_cast<std::size_t>(p->wx) >> 1) * 4)] != 0 &&
                      obstacle_[table_->at(row, p->x)] != 0 && obstacle_[table_->at(wrow, p->wx)] != 0;
      if (p->gap) run = 0;
      if (ob && (run > 0 || !p->beyond)) {
        if (run++ == 0) run_start = p;
        missed = 0;
      } else if (run > 0 && ++missed > 1) {
        run = 0;  // a run bridges one point that noise took out of a robot, not two
      }
      if (run == need && !hit) hit = run_start;
    }
    if (!hit) continue;
    auto& sec = out.sectors[static_cast<std::size_t>(r / per)];
    if (!sec.found || hit->dist < sec.distance_m) {
      sec.found = true;
      sec.u = hit->x;
      sec.v = hit->y;
      sec.distance_m = hit->dist;
      sec.bearing_rad = hit->bearing;
    }
    if (hit->dist < nearest) {
      nearest = hit->dist;
      sum.found = true;
      sum.u = hit->x;
      sum.v = hit->y;
      sum.distance_m = hit->dist;
      sum.on_ground = metric_;
      if (metric_) sum.ground = GroundPos{hit->dist * std::cos(hit->bearing), hit->dist * std::sin(hit->bearing)};
      sum.confidence = 1.f;
    }
  }
  sum.pixels_visited = reads_;
  return TrackError::ok;
}

}  // namespace reflex::vision
