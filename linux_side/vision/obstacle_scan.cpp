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
  if (!mask.empty() && mask.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
    return fail(Errc::size_mismatch, who + "self mask has " + std::to_string(mask.size()) + " pixels, frames " + std::to_string(w * h));
  std::unique_ptr<ObstacleScan> s(new ObstacleScan(p, w, h, table));
  s->min_run_px_ = std::max(2, static_cast<int>(std::lround(p.min_run * static_cast<float>(h))));
  ClassMask free = p.free_classes;
  if (free & bit(ColourClass::ball)) free = static_cast<ClassMask>(free | bit(table.ball_class()));
  for (int m = 0; m < 256; ++m)
    s->obstacle_[static_cast<std::size_t>(m)] =
        p.rule == ScanParams::Rule::classes ? (m & p.obstacle_classes) != 0 : (m & free) == 0;
  const double cx = static_cast<double>(p.centre_u) * (w - 1), cy = static_cast<double>(p.centre_v) * (h - 1);
  const double r0 = static_cast<double>(p.r_min) * h, r1 = static_cast<double>(p.r_max) * h;
  const int len = static_cast<int>(std::floor(r1 - r0)) + 1;
  const int width_px = p.min_width > 0 ? std::max(1, static_cast<int>(std::lround(p.min_width * static_cast<float>(h)))) : 0;
  s->bound_ = static_cast<std::uint32_t>(p.rays * len * (width_px > 0 ? 2 : 1));
  s->metric_ = geo != nullptr;
  const double span = p.angle_to_deg - p.angle_from_deg;
  for (int r = 0; r < p.rays; ++r) {
    s->ray_start_.push_back(static_cast<std::uint32_t>(s->pts_.size()));
    // Ray angles at the centres of equal slices (a full circle does not repeat its end).
    const double a_deg = p.angle_from_deg + span * (r + 0.5) / p.rays;
    const double a = a_deg * 3.14159265358979323846 / 180.0;
    const double dx = std::sin(a), dy = -std::cos(a);
    int lx = -1, ly = -1;
    bool gap = false;
    for (int k = 0; k < len; ++k) {
      const double rr = r0 + k;
      const int x = static_cast<int>(std::lround(cx + dx * rr)), y = static_cast<int>(std::lround(cy + dy * rr));
      if (x < 0 || x >= w || y < 0 || y >= h) continue;
      if (x == lx && y == ly) continue;
      lx = x;
      ly = y;
      if (!mask.empty() && mask[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)]) {
        gap = true;  // our own robot: never an obstacle, and no run continues across it
        continue;
      }
      // The width partner: width_px to the ray's left (across it), if in the image and not us.
      int wx = static_cast<int>(std::lround(cx + dx * rr - dy * width_px)), wy = static_cast<int>(std::lround(cy + dy * rr + dx * width_px));
      if (width_px == 0 || wx < 0 || wx >= w || wy < 0 || wy >= h ||
          (!mask.empty() && mask[static_cast<std::size_t>(wy) * static_cast<std::size_t>(w) + static_cast<std::size_t>(wx)]))
        wx = x, wy = y;
      Point pt{static_cast<std::uint16_t>(x), static_cast<std::uint16_t>(y), static_cast<std::uint16_t>(wx), static_cast<std::uint16_t>(wy),
               static_cast<std::uint8_t>(gap ? 1 : 0), static_cast<float>(rr), static_cast<float>(a)};
      if (geo) {
        GroundPos g;
        if (!geo->to_ground(static_cast<float>(x), static_cast<float>(y), 0.f, g)) continue;  // not floor: not scanned
        pt.dist = std::sqrt(g.x * g.x + g.y * g.y);
        pt.bearing = std::atan2(g.y, g.x);
        if (p.max_distance_m > 0 && pt.dist > p.max_distance_m) break;  // rays run outwards
      }
      gap = false;
      s->pts_.push_back(pt);
    }
  }
  s->ray_start_.push_back(static_cast<std::uint32_t>(s->pts_.size()));
  s->reads_ = static_cast<std::uint32_t>(s->pts_.size() * (width_px > 0 ? 2 : 1));
  return s;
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
    int run = 0;
    const Point* run_start = nullptr;
    // Read the whole line even after a hit: constant cost, no scene-dependent branch out.
    for (const Point* p = b; p != e; ++p) {
      // Both the point and its width partner (the same pixel when there is none): every point
      // costs the same two reads, whatever the scene.
      const std::uint8_t* pair = f.row(p->y) + (static_cast<std::size_t>(p->x) >> 1) * 4;
      const std::uint8_t* wpair = f.row(p->wy) + (static_cast<std::size_t>(p->wx) >> 1) * 4;
      const bool ob = obstacle_[table_->y(pair[(p->x & 1) * 2]) & table_->uv(pair[1], pair[3])] != 0 &&
                      obstacle_[table_->y(wpair[(p->wx & 1) * 2]) & table_->uv(wpair[1], wpair[3])] != 0;
      if (p->gap) run = 0;
      run = ob ? run + 1 : 0;
      if (run == 1) run_start = p;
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
