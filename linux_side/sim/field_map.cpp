// Field raster: paint carpet, then the markings (outer edges of the lines on the nominal
// dimensions, lines lying inside), later markings over earlier ones.
#include "linux_side/sim/field_map.hpp"

#include <algorithm>
#include <cmath>

namespace reflex::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kSampleStep = 0.05;  // m between line samples
}  // namespace

FieldMap::FieldMap(const FieldSpec& f) {
  const double hl = f.length / 2, hw = f.width / 2, lw = f.line_width;
  const double ex = hl + f.margin + 0.5, ey = hw + f.margin + 0.5;  // raster: carpet + 0.5 m floor
  x0_ = -ex;
  y0_ = -ey;
  nx_ = static_cast<long>(std::ceil(2 * ex * inv_res_));
  ny_ = static_cast<long>(std::ceil(2 * ey * inv_res_));
  cells_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), kCellFloor);
  rect(-hl - f.margin, hl + f.margin, -hw - f.margin, hw + f.margin, kCellCarpet);

  const auto line = [](LineType t) { return static_cast<std::uint8_t>(kCellLine0 + static_cast<int>(t)); };
  // Centre circle and centre line.
  ring(0, 0, f.centre_circle_radius, lw, line(LineType::circle), 0, 0);
  arc_samples(0, 0, f.centre_circle_radius - lw / 2, 0, 2 * kPi, LineType::circle);
  rect(-lw / 2, lw / 2, -hw, hw, line(LineType::centre));
  seg_samples(0, -hw + lw, 0, hw - lw, LineType::centre);
  for (double s : {-1.0, 1.0}) {
    // Goal and penalty areas: a line parallel to the goal line and two towards it.
    for (auto [depth, width] : {std::pair{f.goal_area_depth, f.goal_area_width}, std::pair{f.penalty_area_depth, f.penalty_area_width}}) {
      const double xa = s * (hl - depth);  // outer edge of the parallel line (towards the centre)
      const double xin = s * (hl - depth + lw);
      rect(std::min(xa, xin), std::max(xa, xin), -width / 2, width / 2, line(LineType::area));
      seg_samples(s * (hl - depth + lw / 2), -width / 2 + lw / 2, s * (hl - depth + lw / 2), width / 2 - lw / 2, LineType::area);
      for (double t : {-1.0, 1.0}) {
        const double y_out = t * width / 2, y_in = t * (width / 2 - lw);
        rect(std::min(s * hl, xa), std::max(s * hl, xa), std::min(y_out, y_in), std::max(y_out, y_in), line(LineType::area));
        seg_samples(s * (hl - lw), t * (width / 2 - lw / 2), s * (hl - depth + lw), t * (width / 2 - lw / 2), LineType::area);
      }
    }
    // Corner arcs (quarter circles inside the field).
    if (f.corner_arc_radius > lw) {
      for (double t : {-1.0, 1.0}) {
        ring(s * hl, t * hw, f.corner_arc_radius, lw, line(LineType::corner_arc), s < 0 ? 1 : -1, t < 0 ? 1 : -1);
        const double a0 = std::atan2(-t, 0.0), a1 = std::atan2(0.0, -s);
        double lo = std::min(a0, a1), hi = std::max(a0, a1);
        if (hi - lo > kPi) std::swap(lo, hi), hi += 2 * kPi;
        arc_samples(s * hl, t * hw, f.corner_arc_radius - lw / 2, lo, hi, LineType::corner_arc);
      }
    }
  }
  // Outer lines last: side lines and goal lines.
  rect(-hl, hl, hw - lw, hw, line(LineType::side));
  rect(-hl, hl, -hw, -hw + lw, line(LineType::side));
  seg_samples(-hl, hw - lw / 2, hl, hw - lw / 2, LineType::side);
  seg_samples(-hl, -hw + lw / 2, hl, -hw + lw / 2, LineType::side);
  rect(hl - lw, hl, -hw, hw, line(LineType::goal));
  rect(-hl, -hl + lw, -hw, hw, line(LineType::goal));
  seg_samples(hl - lw / 2, -hw + lw, hl - lw / 2, hw - lw, LineType::goal);
  seg_samples(-hl + lw / 2, -hw + lw, -hl + lw / 2, hw - lw, LineType::goal);
}

void FieldMap::rect(double x0, double x1, double y0, double y1, std::uint8_t v) {
  const long i0 = std::max(0L, static_cast<long>(std::floor((x0 - x0_) * inv_res_)));
  const long i1 = std::min(nx_, static_cast<long>(std::ceil((x1 - x0_) * inv_res_)));
  const long j0 = std::max(0L, static_cast<long>(std::floor((y0 - y0_) * inv_res_)));
  const long j1 = std::min(ny_, static_cast<long>(std::ceil((y1 - y0_) * inv_res_)));
  for (long j = j0; j < j1; ++j)
    std::fill(cells_.begin() + j * nx_ + i0, cells_.begin() + j * nx_ + i1, v);
}

void FieldMap::ring(double cx, double cy, double r_out, double width, std::uint8_t v, int qx, int qy) {
  const double r_in = r_out - width;
  const long i0 = std::max(0L, static_cast<long>((cx - r_out - x0_) * inv_res_));
  const long i1 = std::min(nx_, static_cast<long>((cx + r_out - x0_) * inv_res_) + 1);
  const long j0 = std::max(0L, static_cast<long>((cy - r_out - y0_) * inv_res_));
  const long j1 = std::min(ny_, static_cast<long>((cy + r_out - y0_) * inv_res_) + 1);
  for (long j = j0; j < j1; ++j) {
    const double y = y0_ + (static_cast<double>(j) + 0.5) * res_ - cy;
    if (qy != 0 && y * qy < 0) continue;
    for (long i = i0; i < i1; ++i) {
      const double x = x0_ + (static_cast<double>(i) + 0.5) * res_ - cx;
      if (qx != 0 && x * qx < 0) continue;
      const double r2 = x * x + y * y;
      if (r2 <= r_out * r_out && r2 >= r_in * r_in) cells_[static_cast<std::size_t>(j * nx_ + i)] = v;
    }
  }
}

void FieldMap::seg_samples(double x0, double y0, double x1, double y1, LineType t) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  const int n = std::max(1, static_cast<int>(len / kSampleStep));
  for (int i = 0; i <= n; ++i) {
    const double f = static_cast<double>(i) / n;
    samples_.push_back({x0 + f * (x1 - x0), y0 + f * (y1 - y0), t});
  }
}

void FieldMap::arc_samples(double cx, double cy, double r, double a0, double a1, LineType t) {
  const int n = std::max(2, static_cast<int>(r * (a1 - a0) / kSampleStep));
  for (int i = 0; i < n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    samples_.push_back({cx + r * std::cos(a), cy + r * std::sin(a), t});
  }
}

}  // namespace reflex::sim
