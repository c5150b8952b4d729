// Ball detector: size-driven grid, run components, fine look with a circle fit, scoring.
#include "linux_side/vision/ball_detector.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace reflex::vision {

namespace {
constexpr float kPi = 3.14159265f;
// Fine-window codes. kFieldPx is carpet, kLinePx a line (or anything white: a highlight on the ball).
// kMixPx is a mix of ball and carpet colour (see BallParams::blend_min_share): part of a blob grown
// from ball colour, never its seed.
enum Fine : std::uint8_t { kOther = 0, kBallPx = 1, kFieldPx = 2, kMasked = 3, kBlob = 4, kMaskedSeen = 5, kLinePx = 6, kMixPx = 7 };
constexpr int kRing = 24;
// The ring's directions: 0 = up, clockwise (computed once, at the first create()).
struct RingDirs {
  float s[kRing], c[kRing];
};
const RingDirs& ring_dirs() noexcept {
  static const RingDirs d = [] {
    RingDirs r{};
    for (int k = 0; k < kRing; ++k) {
      const float a = 2 * kPi * (static_cast<float>(k) + 0.5f) / kRing;
      r.s[k] = std::sin(a), r.c[k] = std::cos(a);
    }
    return r;
  }();
  return d;
}
constexpr int kMaxPoints = 4 * 56;
// What the fine look takes for the carpet around and under a ball: the field and its lines.
constexpr ClassMask kGrass = static_cast<ClassMask>(bit(ColourClass::field) | bit(ColourClass::line));
constexpr int kStandRows = 24, kStripPairs = 8;
constexpr int kStandReads = kStandRows * 4 * kStripPairs;  // per row: the strip and its two halves, two rows each

float clamp01(float v) noexcept { return std::clamp(v, 0.f, 1.f); }
// Asks for the cache lines of bytes [p, p + n) ahead of their use: a frame arrives cold (written by
// the camera's DMA), and a grid row is too short for the hardware prefetcher to get going, so its
// misses would otherwise be paid one after the other.
void prefetch(const std::uint8_t* p, std::size_t n) noexcept {
  for (std::size_t k = 0; k < n; k += 64) __builtin_prefetch(p + k);
  if (n) __builtin_prefetch(p + n - 1);
}
bool masked(std::uint8_t code) noexcept { return code == kMasked || code == kMaskedSeen; }

// Bit i set where codes[i] is `code`, for i < n <= 64. Reads up to 64 bytes from `codes` (16 at
// a time with SSE2; fine_ is 64 bytes longer than its windows for that).
std::uint64_t code_bits(const std::uint8_t* codes, int n, std::uint8_t code) noexcept {
  std::uint64_t bits = 0;
#if defined(__SSE2__)
  const __m128i want = _mm_set1_epi8(static_cast<char>(code));
  for (int k = 0; k < n; k += 16) {
    const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(codes + k));
    bits |= static_cast<std::uint64_t>(static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(c, want)))) << k;
  }
#else
  for (int i = 0; i < n; ++i) bits |= static_cast<std::uint64_t>(codes[i] == code) << i;
#endif
  return n >= 64 ? bits : bits & ((1ull << n) - 1);
}
// The length of (x, y): std::hypot guards against overflow at many times the cost, and the fits
// call this for every silhouette point of every trial.
float len(float x, float y) noexcept { return std::sqrt(x * x + y * y); }

// Kasa circle fit (algebraic least squares) of points relative to their mean. False if degenerate.
bool fit_circle(const float* xs, const float* ys, int n, float& cx, float& cy, float& r) noexcept {
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) mx += xs[i], my += ys[i];
  mx /= n;
  my /= n;
  double sxx = 0, sxy = 0, syy = 0, sx = 0, sy = 0, sz = 0, sxz = 0, syz = 0;
  for (int i = 0; i < n; ++i) {
    const double x = xs[i] - mx, y = ys[i] - my, z = x * x + y * y;
    sxx += x * x, sxy += x * y, syy += y * y, sx += x, sy += y, sz += z, sxz += x * z, syz += y * z;
  }
  // [sxx sxy sx; sxy syy sy; sx sy n] [D E F]' = -[sxz syz sz]'
  const double a[3][3] = {{sxx, sxy, sx}, {sxy, syy, sy}, {sx, sy, static_cast<double>(n)}};
  const double b[3] = {-sxz, -syz, -sz};
  auto det3 = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  const double d = det3(a);
  if (!(std::abs(d) > 1e-9)) return false;
  double sol[3];
  for (int k = 0; k < 3; ++k) {
    double m[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = j == k ? b[i] : a[i][j];
    sol[k] = det3(m) / d;
  }
  const double ccx = -sol[0] / 2, ccy = -sol[1] / 2, r2 = ccx * ccx + ccy * ccy - sol[2];
  if (!(r2 > 0)) return false;
  cx = static_cast<float>(ccx + mx);
  cy = static_cast<float>(ccy + my);
  r = static_cast<float>(std::sqrt(r2));
  return true;
}
}  // namespace

bool ball_params_for(std::string_view kind, BallParams& p) {
  p = BallParams{};
  p.kind = std::string(kind);
  return kind == "ball_front" || kind == "ball_omni";
}

struct BallDetector::Candidate {
  float score = 0, u = 0, v = 0, r = 0, expected = 0;
  std::uint32_t area = 0;
};

BallDetector::BallDetector(const BallParams& p, int w, int h, const ColourTable& t, const GroundModel* g)
    : params_(p), w_(w), h_(h), table_(&t), ground_(g), want_(bit(t.ball_class())), ball_bits_(t, t.ball_class()),
      field_bits_(t, ColourClass::field) {}

void BallDetector::fill_expected() {
  const BallParams& p = params_;
  const int w = w_, h = h_;
  const GroundModel* ground = ground_;
  expected_.assign(static_cast<std::size_t>(cells_x_) * static_cast<std::size_t>(cells_y_), 0.f);
  const float free_r = std::max(p.min_radius_px, p.free_min_radius * static_cast<float>(h));
  for (int cy = 0; cy < cells_y_; ++cy)
    for (int cx = 0; cx < cells_x_; ++cx) {
      const float u = static_cast<float>(std::min(w - 1, cx * kCell + kCell / 2));
      const float v = static_cast<float>(std::min(h - 1, cy * kCell + kCell / 2));
      float e = ground ? ground->sphere_radius_px(u, v, p.radius_m) : free_r;
      // Beyond max_distance_m no ball is searched for: the same range at every resolution.
      if (ground && !within_range(u, v)) e = 0.f;
      expected_[static_cast<std::size_t>(cy * cells_x_ + cx)] = e;
    }
}

void BallDetector::lay_rows() {
  const BallParams& p = params_;
  const int w = w_, h = h_;
  // Grid rows: spacing from the smallest searchable expected radius along each cell row.
  budget_ = static_cast<std::uint32_t>(p.max_pixels_fraction * static_cast<float>(w) * static_cast<float>(h));
  for (float scale = 1.f;; scale *= 1.25f) {
    rows_.clear();
    std::uint64_t cost = 0;
    for (int y = 0; y < h;) {
      const int cy = y / kCell;
      float rmin = 1e9f;
      int x0 = -1, x1 = -1;
      for (int cx = 0; cx < cells_x_; ++cx) {
        const float e = expected_[static_cast<std::size_t>(cy * cells_x_ + cx)];
        if (e < p.min_radius_px) continue;
        rmin = std::min(rmin, e);
        if (x0 < 0) x0 = cx * kCell;
        x1 = std::min(w - 1, cx * kCell + kCell - 1);
      }
      if (x0 < 0) {
        y = (cy + 1) * kCell;
        continue;
      }
      // Along a row the samples are pixel pairs (YUYV: one chroma sample per pair), so no closer
      // than two pixels; a ball of min_radius_px still covers a whole pair of its lit cap.
      const int ystep = std::max(1, static_cast<int>(p.grid_step * rmin * scale)), step = std::max(2, ystep);
      const int first = x0 + std::min(step / 2, x1 - x0);
      bool masked = false;
      if (!mask_.empty())
        for (int x = first; x <= x1 && !masked; ++x) masked = mask_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)] != 0;
      rows_.push_back(Row{y, step, first, x1, masked});
      cost += static_cast<std::uint64_t>((x1 - first) / step + 1);
      y += ystep;
    }
    grid_cost_ = static_cast<std::uint32_t>(std::min<std::uint64_t>(cost, 0xffffffffu));
    if (cost <= static_cast<std::uint64_t>(budget_) * 6 / 10 || scale > 64) break;
  }
}

void BallDetector::make_shade_table() {
  // A shadow scales the carpet's brightness and chroma down together and keeps its hue; a strip
  // that straddles a line's edge is a blend of carpet and white, brighter and paler, same hue.
  // So: the field's hue (a little wider: the mean of a noisy strip), brightness from 40 % of its
  // lower end up to the line's upper end, chroma from 40 % of its lower end. The hall floor (grey,
  // beige) and what lies on it have other hues.
  const YmpRange* field = table_->region(ColourClass::field);
  if (!field) return;
  const YmpRange* line = table_->region(ColourClass::line);
  YmpRange r = *field;
  r.y_min = 0.4 * field->y_min;
  r.y_max = std::max(field->y_max, line ? line->y_max : 255.0);
  r.m_min = 0.4 * field->m_min;
  constexpr double kHueMargin = 12;
  const double hue_width = field->p_to >= field->p_from ? field->p_to - field->p_from : field->p_to + 360 - field->p_from;
  if (hue_width + 2 * kHueMargin < 360) {
    r.p_from = std::fmod(field->p_from - kHueMargin + 360, 360);
    r.p_to = std::fmod(field->p_to + kHueMargin, 360);
  }
  shade_.set_ranges(table_->calibration_range(), table_->frame_range());
  shade_.add(ColourClass::field, r);
}

void BallDetector::make_blend_table() {
  const BallParams& p = params_;
  const YmpRange* ball = table_->region(table_->ball_class());
  const YmpRange* field = table_->region(ColourClass::field);
  if (!(p.blend_min_share > 0 && p.blend_min_share < 1) || !ball || !field) return;
  // The classes' centres in the UV plane, and the mixes between them: how far past the ball's hue
  // range they reach (on the side the carpet lies), and their largest M.
  auto centre = [](const YmpRange& r, double& u, double& v) {
    const double width = r.p_to >= r.p_from ? r.p_to - r.p_from : r.p_to + 360 - r.p_from;
    const double a = (r.p_from + 0.5 * width) * kPi / 180, m = 0.5 * (r.m_min + std::min(r.m_max, 200.0));
    u = m * std::cos(a), v = m * std::sin(a);
  };
  double bu, bv, fu, fv;
  centre(*ball, bu, bv);
  centre(*field, fu, fv);
  double m_hi = 0, past_to = 0, before_from = 0;
  for (double a = p.blend_min_share; a < 1.0; a += 0.05) {
    const double u = a * bu + (1 - a) * fu, v = a * bv + (1 - a) * fv;
    const double ph = std::fmod(std::atan2(v, u) * 180 / kPi + 360, 360), m = std::sqrt(u * u + v * v);
    if (ball->contains_mp(std::clamp(m, ball->m_min, ball->m_max), ph)) continue;  // the ball's own hue
    const double after = std::fmod(ph - ball->p_to + 360, 360), before = std::fmod(ball->p_from - ph + 360, 360);
    (after < before ? past_to : before_from) = std::max(after < before ? past_to : before_from, std::min(after, before));
    m_hi = std::max(m_hi, m);
  }
  if (m_hi <= 0) return;
  // From the ball's edge to the last mix, and a few degrees of noise beyond.
  YmpRange r = *ball;
  constexpr double kMargin = 4;
  if (past_to >= before_from) {
    r.p_from = ball->p_to, r.p_to = std::fmod(ball->p_to + past_to + kMargin, 360);
  } else {
    r.p_from = std::fmod(ball->p_from - before_from - kMargin + 360, 360), r.p_to = ball->p_from;
  }
  r.m_min = p.blend_min_m * ball->m_min;
  r.m_max = 1.15 * m_hi;
  own_ = *table_;
  blend_ = own_.add_on_free_class(r);
  if (blend_) table_ = &own_;
}

void BallDetector::make_fine_codes() {
  for (unsigned m = 0; m < 256; ++m)
    fine_code_[m] = (m & want_)                   ? kBallPx
                    : (m & blend_)                ? kMixPx
                    : (m & bit(ColourClass::field)) ? kFieldPx
                    : (m & kGrass)                ? kLinePx
                                                  : kOther;
}

void BallDetector::find_hot_lines() {
  // A fine look classifies the window around a candidate in table_ (ball, its mixes with the
  // carpet, carpet, lines: anything else is "other" to it) and the ring and the strips below it
  // also in shade_. Those tables are 64 KiB each and a frame arrives after other work has pushed
  // them out of the cache; the entries of these classes lie on a few hundred of their lines.
  const ClassMask fine = static_cast<ClassMask>(want_ | blend_ | kGrass);
  auto add = [this](const ColourTable& t, ClassMask classes) {
    for (unsigned k = 0; k < 256; k += 64) hot_lines_.push_back(t.y_table() + k);
    for (unsigned k = 0; k < ColourTable::kUvLines; ++k) {
      const ClassMask* line = t.uv_line(k);
      bool hot = false;
      for (unsigned e = 0; e < 64 && !hot; ++e) hot = (line[e] & classes) != 0;
      if (hot) hot_lines_.push_back(line);
    }
  };
  add(*table_, fine);
  add(shade_, bit(ColourClass::field));
}

void BallDetector::prefetch_hot_lines(std::size_t k, std::size_t parts) const noexcept {
  const std::size_t n = hot_lines_.size(), from = k * n / parts, to = (k + 1) * n / parts;
  for (std::size_t i = from; i < to; ++i) __builtin_prefetch(hot_lines_[i], 0, 2);
}

void BallDetector::index_mask() {
  if (mask_.empty()) return;
  mask_x0_.assign(static_cast<std::size_t>(h_), static_cast<std::int16_t>(w_));
  mask_x1_.assign(static_cast<std::size_t>(h_), -1);
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x)
      if (mask_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x)]) {
        auto& x0 = mask_x0_[static_cast<std::size_t>(y)];
        x0 = std::min(x0, static_cast<std::int16_t>(x));
        mask_x1_[static_cast<std::size_t>(y)] = static_cast<std::int16_t>(x);
      }
}

bool BallDetector::row_masked(int y, int x0, int x1) const noexcept {
  return !mask_.empty() && mask_x1_[static_cast<std::size_t>(y)] >= x0 && mask_x0_[static_cast<std::size_t>(y)] <= x1;
}

void BallDetector::place_noise_points() {
  // Noise sample points: 24 on each of 16 grid rows spread over the searched rows (where the carpet
  // is), at grid samples: the search reads those cache lines next, so the estimate costs few
  // memory reads of its own.
  const std::size_t n = rows_.size();
  if (n == 0) return;
  for (std::size_t j = 0; j < 16; ++j) {
    const Row& g = rows_[j * (n - 1) / 15];
    for (int i = 0; i < 24; ++i) {
      const int x = (g.x0 + (g.x1 - g.x0) * i / 23 / g.step * g.step) & ~1;
      noise_pts_.push_back(static_cast<std::uint32_t>(g.y * w_ + x));
    }
  }
}

Result<std::unique_ptr<BallDetector>> BallDetector::create(const BallParams& p, int w, int h, const ColourTable& table,
                                                           const GroundModel* ground, std::span<const std::uint8_t> self_mask) {
  const std::string who = "tracker " + p.kind + ": ";
  if (w <= 0 || h <= 0 || w % 2 || w > 4096 || h > 4096)
    return fail(Errc::invalid_argument, who + "frame size " + std::to_string(w) + "x" + std::to_string(h) +
                                            " must be positive, even in width, <= 4096");
  if (ground && (ground->width() != w || ground->height() != h))
    return fail(Errc::size_mismatch, who + "ground model is " + std::to_string(ground->width()) + "x" +
                                         std::to_string(ground->height()) + ", frames are " + std::to_string(w) + "x" + std::to_string(h));
  if (!self_mask.empty() && self_mask.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
    return fail(Errc::size_mismatch, who + "self mask has " + std::to_string(self_mask.size()) + " pixels, frames " +
                                         std::to_string(w * h));
  if (!(p.grid_step > 0.05f && p.grid_step <= 4) || !(p.radius_m > 0) || !(p.min_size_ratio > 0 && p.min_size_ratio < p.max_size_ratio) ||
      p.max_candidates < 1 || p.max_candidates > 64 || !(p.max_pixels_fraction > 0 && p.max_pixels_fraction <= 1))
    return fail(Errc::invalid_argument, who + "bad parameters (grid_step, radius_m, size ratios, max_candidates, max_pixels_fraction)");
  std::unique_ptr<BallDetector> d(new BallDetector(p, w, h, table, ground));
  (void)ring_dirs();  // its one-time initialisation here, not in the first frame's search
  d->mask_.assign(self_mask.begin(), self_mask.end());
  d->index_mask();
  d->cells_x_ = (w + kCell - 1) / kCell;
  d->cells_y_ = (h + kCell - 1) / kCell;
  d->make_shade_table();
  d->make_blend_table();
  d->make_fine_codes();
  d->find_hot_lines();
  d->fill_expected();
  d->lay_rows();
  d->place_noise_points();
  const std::size_t max_runs = d->grid_cost_ / 2 + d->rows_.size() + 1;
  d->runs_.resize(max_runs);
  d->comps_.resize(max_runs);
  d->order_.resize(max_runs);
  d->row_first_.resize(d->rows_.size() + 1);
  d->fine_.resize(static_cast<std::size_t>(kFine) * kFine + 64);
  return d;
}

float BallDetector::table_radius(float u, float v) const noexcept {
  // Bilinear between the cell centres; next to a cell without a ball (beyond the range, off the
  // floor) the nearest cell's value.
  const float fx = std::clamp(u / kCell - 0.5f, 0.f, static_cast<float>(cells_x_ - 1));
  const float fy = std::clamp(v / kCell - 0.5f, 0.f, static_cast<float>(cells_y_ - 1));
  const int i0 = static_cast<int>(fx), j0 = static_cast<int>(fy);
  const int i1 = std::min(i0 + 1, cells_x_ - 1), j1 = std::min(j0 + 1, cells_y_ - 1);
  const float ax = fx - static_cast<float>(i0), ay = fy - static_cast<float>(j0);
  auto at = [this](int i, int j) { return expected_[static_cast<std::size_t>(j * cells_x_ + i)]; };
  const float e00 = at(i0, j0), e10 = at(i1, j0), e01 = at(i0, j1), e11 = at(i1, j1);
  if (!(e00 > 0 && e10 > 0 && e01 > 0 && e11 > 0))
    return at(ax < 0.5f ? i0 : i1, ay < 0.5f ? j0 : j1);
  return (1 - ay) * ((1 - ax) * e00 + ax * e10) + ay * ((1 - ax) * e01 + ax * e11);
}

float BallDetector::centre_height() const noexcept {
  return ground_->kind() == geometry::CameraKind::perspective ? params_.radius_m : 0.f;
}

bool BallDetector::within_range(float u, float v) const noexcept {
  GroundPos g;
  return !(params_.max_distance_m > 0) ||
         (ground_->to_ground(u, v, centre_height(), g) && std::hypot(g.x, g.y) <= params_.max_distance_m);
}

bool BallDetector::in_range(float u, float v) const noexcept {
  // The grid searches the cells whose centres are in range; a ball found at a cell's far edge can
  // lie beyond, and is not reported either (what lies there at the front camera's far edge is
  // mostly noise on the hall floor). Only where the centre maps to the floor exactly (a
  // perspective camera, at the ball's height): the omni mirror maps it at floor height, farther
  // out than the ball is.
  return !ground_ || ground_->kind() != geometry::CameraKind::perspective || within_range(u, v);
}

float BallDetector::expected_radius(float u, float v) const noexcept {
  if (!ground_) return expected_[0];
  if (!(u >= 0 && v >= 0 && u < static_cast<float>(w_) && v < static_cast<float>(h_))) return 0.f;
  return ground_->sphere_radius_px(u, v, params_.radius_m);
}

float BallDetector::measure_noise(const ImageView& f, std::uint32_t& reads) const noexcept {
  // The points' cache lines are asked for first: a cold frame's misses then overlap.
  const PointDecoder at(w_);
  for (const std::uint32_t p : noise_pts_) __builtin_prefetch(at.pair(f, p));
  return estimate_noise(f, field_bits_, noise_pts_, reads);
}

int BallDetector::find_root(int i) noexcept {
  while (runs_[static_cast<std::size_t>(i)].parent != i) {
    auto& r = runs_[static_cast<std::size_t>(i)];
    r.parent = runs_[static_cast<std::size_t>(r.parent)].parent;  // path halving
    i = r.parent;
  }
  return i;
}

TrackError BallDetector::track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept {
  out.lines.n_points = out.lines.n_lines = 0;
  out.obstacles.n_sectors = 0;
  return find(frame, info, in, out.object, out.state);
}

// One fine look's state: its window of samples, the blob in it, its silhouette points and the
// circle fitted to them.
struct BallDetector::Look {
  float cx = 0, cy = 0, re = 0, scale = 0;    // the component's centre, the expected radius there, the size scale
  int wx0 = 0, wx1 = 0, wy0 = 0, wy1 = 0;     // the window (pixels)
  int s = 1, nx = 0, ny = 0;                  // its sampling step and size (samples)
  int count = 0, bi0 = 0, bi1 = 0, bj0 = 0, bj1 = 0;  // the blob: its samples and extent (in samples)
  int edge[4] = {0, 0, 0, 0};  // its samples on the window's left, right, top and bottom edge
  float px[kMaxPoints], py[kMaxPoints];       // silhouette points
  std::int8_t side[kMaxPoints];  // -1 a row's left end, +1 its right end, 0 a column's top / bottom
  int np = 0;
  float u = 0, v = 0, r = 0, rms = 0, blur = 0;  // the fitted circle and the motion-blur length
  bool fitted = false;
  float q = 0, round = 0;  // size against the expected one, roundness
  float ms[256];           // the modulus of its pixels (chroma depth)
  int m_n = 0;

  // The pixel column / row of sample column i / row j.
  float X(int i) const noexcept { return static_cast<float>(wx0 + i * s); }
  float Y(int j) const noexcept { return static_cast<float>(wy0 + j * s); }
  // The blob's width and height (pixels).
  float bw() const noexcept { return static_cast<float>(bi1 - bi0 + 1) * static_cast<float>(s); }
  float bh() const noexcept { return static_cast<float>(bj1 - bj0 + 1) * static_cast<float>(s); }
  // Whether a circle is of a ball's size and near the blob.
  bool plausible(float cu, float cv, float cr) const noexcept {
    return cr > 0.3f * scale && cr < 3.f * scale && cu > X(bi0) - cr && cu < X(bi1) + cr && cv > Y(bj0) - cr && cv < Y(bj1) + cr;
  }
  void add(float x, float y, int sd) noexcept {
    if (np < kMaxPoints) px[np] = x, py[np] = y, side[np] = static_cast<std::int8_t>(sd), ++np;
  }
};

namespace {
// The rms distance of points from a circle.
float residual(const float* xs, const float* ys, int n, float cu, float cv, float cr) noexcept {
  double e = 0;
  for (int k = 0; k < n; ++k) {
    const double d = len(xs[k] - cu, ys[k] - cv) - cr;
    e += d * d;
  }
  return static_cast<float>(std::sqrt(e / std::max(1, n)));
}
}  // namespace

bool BallDetector::open_window(const Comp& c, Look& L, std::uint32_t reads, bool& over) const noexcept {
  L.cx = 0.5f * static_cast<float>(c.x0 + c.x1), L.cy = 0.5f * static_cast<float>(c.y0 + c.y1);
  const float rc = 0.5f * static_cast<float>(std::max(c.x1 - c.x0, c.y1 - c.y0) + 1);
  L.re = ground_ ? table_radius(L.cx, L.cy) : 0.f;
  if (ground_ && L.re <= 0) return false;
  L.scale = std::max(L.re, rc);
  // The fine window: the component and a margin, sampled at about a fifth of the radius.
  const float half = 1.6f * L.scale + 2.f;
  L.wx0 = std::max(0, static_cast<int>(std::floor(L.cx - half))), L.wx1 = std::min(w_ - 1, static_cast<int>(std::ceil(L.cx + half)));
  L.wy0 = std::max(0, static_cast<int>(std::floor(L.cy - half))), L.wy1 = std::min(h_ - 1, static_cast<int>(std::ceil(L.cy + half)));
  int s = std::max(1, static_cast<int>((L.re > 0 ? L.re : rc) / 5.f));
  while ((L.wx1 - L.wx0) / s + 1 > kFine || (L.wy1 - L.wy0) / s + 1 > kFine) ++s;
  L.s = s;
  L.nx = (L.wx1 - L.wx0) / s + 1, L.ny = (L.wy1 - L.wy0) / s + 1;
  // Its worst cost: the samples, the ring and every silhouette point's walk.
  if (reads + static_cast<std::uint32_t>(L.nx * L.ny + kRing + 2 * (L.nx + L.ny) * s + kStandReads + 256) > budget_) {
    over = true;
    return false;
  }
  return true;
}

int BallDetector::sample_window(const ImageView& f, const Look& L, std::uint32_t& reads) noexcept {
  // The samples' codes first, then the seed among them: the codes' loop has no branch on a colour
  // (a table read that misses the cache would hold up every sample after it), and what it reads of
  // the detector is in locals (its byte stores would otherwise make every member be read again).
  std::uint8_t* fine = fine_.data();
  const int nx = L.nx, ny = L.ny, s = L.s, wx0 = L.wx0, w = w_, h = h_, wx_last = wx0 + (nx - 1) * s;
  const std::uint8_t* mask = mask_.empty() ? nullptr : mask_.data();
  const std::uint8_t* code_of = fine_code_.data();
  const ColourTable& t = *table_;
  const bool blocks = blocks_;
  for (int j = 0; j < ny; ++j) {
    const int y = L.wy0 + j * s;
    const std::uint8_t* row = f.row(y);
    const std::uint8_t* below = f.row(y + 1 < h ? y + 1 : y);
    std::uint8_t* out = fine + j * nx;
    if (blocks) {
      for (int i = 0; i < nx; ++i) {
        const std::size_t off = (static_cast<unsigned>(wx0 + i * s) >> 1) * 4;
        out[i] = code_of[t.mean_of_pairs(row + off, below + off)];
      }
    } else {
      for (int i = 0; i < nx; ++i) out[i] = code_of[t.at(row, wx0 + i * s)];
    }
    bits_.own[j] = 0;
    if (row_masked(y, wx0, wx_last)) {
      const std::uint8_t* mrow = mask + static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
      for (int i = 0; i < nx; ++i)
        if (mrow[wx0 + i * s]) out[i] = kMasked;
      bits_.own[j] = code_bits(out, nx, kMasked);
    }
  }
  // The ball and grow samples of each row as bit sets, then the seed: the first (in raster order)
  // of the ball samples nearest the centre.
  static_assert(kFine <= 64, "a window row's samples are one 64-bit set");
  const std::uint8_t mix = grows_mixes(L) ? kMixPx : kBallPx;
  int seed = -1;
  float best_d = 1e30f;
  for (int j = 0; j < ny; ++j) {
    const std::uint8_t* codes = fine + j * nx;
    const std::uint64_t ball = code_bits(codes, nx, kBallPx);
    bits_.grow[j] = mix == kBallPx ? ball : ball | code_bits(codes, nx, kMixPx);
    const float dy = static_cast<float>(L.wy0 + j * s) - L.cy, dy2 = dy * dy;
    for (std::uint64_t b = ball; b; b &= b - 1) {
      const int i = std::countr_zero(b);
      const float dx = static_cast<float>(wx0 + i * s) - L.cx, d = dx * dx + dy2;
      if (d < best_d) best_d = d, seed = j * nx + i;
    }
  }
  reads += static_cast<std::uint32_t>(nx * ny);
  return seed;
}

bool BallDetector::grows_mixes(const Look& L) const noexcept {
  return blend_ && !blocks_ && L.re >= params_.tiny_radius_px;
}

void BallDetector::grow_blob(Look& L, int seed) noexcept {
  // The blob is every sample reachable from the seed in steps of up to two samples (so a seam or a
  // one-sample gap does not split the ball) through the grow samples (ball, and the ball-carpet
  // mixes where grows_mixes(): see there), and through our own robot's pixels (a mirror support
  // across the ball: crossed from a neighbour one sample away, not counted). Grown on whole rows
  // as bit sets: each row takes what its neighbourhood in the rows two above to two below reaches,
  // in sweeps down and up until nothing changes (a ball-sized blob settles in two or three).
  const int nx = L.nx, ny = L.ny;
  const std::uint64_t cols = nx >= 64 ? ~0ull : (1ull << nx) - 1;
  std::uint64_t* reach = bits_.reach + 2;  // reach[-2..ny+1]
  for (int j = -2; j < ny + 2; ++j) reach[j] = 0;
  const int sj = seed / nx;
  reach[sj] = 1ull << (seed % nx);
  auto widen = [cols](std::uint64_t x, int by) {
    std::uint64_t w = x | (x << 1) | (x >> 1);
    if (by == 2) w |= (x << 2) | (x >> 2);
    return w & cols;
  };
  int lo = sj, hi = sj;  // the rows reached so far
  auto take = [&](int j) {
    const std::uint64_t near2 = widen(reach[j - 2] | reach[j - 1] | reach[j] | reach[j + 1] | reach[j + 2], 2);
    const std::uint64_t near1 = widen(reach[j - 1] | reach[j] | reach[j + 1], 1);
    const std::uint64_t now = reach[j] | (bits_.grow[j] & near2) | (bits_.own[j] & near1);
    if (now == reach[j]) return false;
    reach[j] = now, lo = std::min(lo, j), hi = std::max(hi, j);
    return true;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = std::max(0, lo - 2); j <= std::min(ny - 1, hi + 2); ++j) changed |= take(j);
    for (int j = std::min(ny - 1, hi + 2); j >= std::max(0, lo - 2); --j) changed |= take(j);
  }
  // Its codes in fine_, count and extent.
  std::uint8_t* fine = fine_.data();
  int count = 0, bi0 = nx, bi1 = -1, bj0 = ny, bj1 = -1;
  for (int j = lo; j <= hi; ++j) {
    const std::uint64_t blob = reach[j] & bits_.grow[j];
    for (std::uint64_t b = reach[j] & bits_.own[j]; b; b &= b - 1) fine[j * nx + std::countr_zero(b)] = kMaskedSeen;
    if (!blob) continue;
    for (std::uint64_t b = blob; b; b &= b - 1) fine[j * nx + std::countr_zero(b)] = kBlob;
    count += std::popcount(blob);
    L.edge[0] += static_cast<int>(blob & 1u), L.edge[1] += static_cast<int>((blob >> (nx - 1)) & 1u);
    if (j == 0) L.edge[2] = std::popcount(blob);
    if (j == ny - 1) L.edge[3] = std::popcount(blob);
    bi0 = std::min(bi0, std::countr_zero(blob)), bi1 = std::max(bi1, 63 - std::countl_zero(blob));
    bj0 = std::min(bj0, j), bj1 = j;
  }
  L.count = count, L.bi0 = bi0, L.bi1 = bi1, L.bj0 = bj0, L.bj1 = bj1;
}

void BallDetector::silhouette(const ImageView& f, Look& L, std::uint32_t& reads) const noexcept {
  // Silhouette points: row ends, column tops, and column bottoms that meet the carpet (a bottom
  // against something dark is the shadow's edge, not the ball's). Not at the window / image edge
  // or next to our own robot (an occlusion edge).
  const std::uint8_t* fine = fine_.data();
  const int nx = L.nx, ny = L.ny, s = L.s, wx0 = L.wx0, wy0 = L.wy0;
  // Each silhouette point is refined at full resolution: from the outermost ball sample, walk
  // outwards pixel by pixel (at most one fine step) to the last ball pixel.
  const ClassMask ball = grows_mixes(L) ? static_cast<ClassMask>(want_ | blend_) : want_;
  auto is_ball = [&](int x, int y) {
    if (!mask_.empty() && mask_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x)]) return false;
    return (cls(f, x, y) & ball) != 0;
  };
  auto edge_x = [&](int x, int y, int dir) {  // last ball pixel from x along dir; -1 if at the image edge
    for (int k = 1; k <= s; ++k) {
      const int nxp = x + dir * k;
      ++reads;
      if (nxp < 0 || nxp >= w_) return -1.f;
      if (!is_ball(nxp, y)) return static_cast<float>(x + dir * (k - 1)) + 0.5f * static_cast<float>(dir);
    }
    return static_cast<float>(x + dir * s) + 0.5f * static_cast<float>(dir);
  };
  auto edge_y = [&](int x, int y, int dir) {
    for (int k = 1; k <= s; ++k) {
      const int nyp = y + dir * k;
      ++reads;
      if (nyp < 0 || nyp >= h_) return -1.f;
      if (!is_ball(x, nyp)) return static_cast<float>(y + dir * (k - 1)) + 0.5f * static_cast<float>(dir);
    }
    return static_cast<float>(y + dir * s) + 0.5f * static_cast<float>(dir);
  };
  for (int j = L.bj0; j <= L.bj1; ++j) {
    int l = -1, r = -1;
    for (int i = L.bi0; i <= L.bi1; ++i)
      if (fine[j * nx + i] == kBlob) {
        if (l < 0) l = i;
        r = i;
      }
    if (l < 0) continue;
    const int y = wy0 + j * s;
    if (l > 0 && !masked(fine[j * nx + l - 1]))
      if (const float e = edge_x(wx0 + l * s, y, -1); e >= 0) L.add(e, static_cast<float>(y), -1);
    if (r < nx - 1 && !masked(fine[j * nx + r + 1]) && r != l)
      if (const float e = edge_x(wx0 + r * s, y, 1); e >= 0) L.add(e, static_cast<float>(y), 1);
  }
  for (int i = L.bi0; i <= L.bi1; ++i) {
    int t = -1, b = -1;
    for (int j = L.bj0; j <= L.bj1; ++j)
      if (fine[j * nx + i] == kBlob) {
        if (t < 0) t = j;
        b = j;
      }
    if (t < 0) continue;
    const int x = wx0 + i * s;
    if (t > 0 && !masked(fine[(t - 1) * nx + i]))
      if (const float e = edge_y(x, wy0 + t * s, -1); e >= 0) L.add(static_cast<float>(x), e, 0);
    if (b < ny - 1 && b != t && (fine[(b + 1) * nx + i] == kFieldPx || fine[(b + 1) * nx + i] == kLinePx))
      if (const float e = edge_y(x, wy0 + b * s, 1); e >= 0) L.add(static_cast<float>(x), e, 0);
  }
}

void BallDetector::fit_ball(Look& L) noexcept {
  float qx[kMaxPoints], qy[kMaxPoints];
  const int np = L.np;
  const float* px = L.px;
  const float* py = L.py;
  if (np >= 6 && fit_circle(px, py, np, L.u, L.v, L.r)) {
    L.rms = residual(px, py, np, L.u, L.v, L.r);
    // One refit without the outliers (a seam or a logo on the rim, an occluder's edge).
    if (L.rms > 0.06f * L.r) {
      int m = 0;
      for (int k = 0; k < np; ++k)
        if (std::abs(len(px[k] - L.u, py[k] - L.v) - L.r) <= 2 * L.rms) qx[m] = px[k], qy[m] = py[k], ++m;
      float u2, v2, r2;
      if (m >= 6 && m < np && fit_circle(qx, qy, m, u2, v2, r2))
        L.u = u2, L.v = v2, L.r = r2, L.rms = residual(qx, qy, m, L.u, L.v, L.r);
    }
    L.fitted = L.plausible(L.u, L.v, L.r);
  }
  // Motion blur (the robot turning during the exposure) smears the ball sideways into a stadium:
  // the rows' left ends lie on one circle, their right ends on the same circle L further right.
  // A few L are tried on the row ends; one is kept only if it fits much better than L = 0.
  auto side_fit = [&](float len_l, float& cu, float& cv, float& cr) {
    int m = 0;
    for (int k = 0; k < np; ++k)
      if (L.side[k]) qx[m] = px[k] - static_cast<float>(L.side[k]) * 0.5f * len_l, qy[m] = py[k], ++m;
    if (m < 6 || !fit_circle(qx, qy, m, cu, cv, cr)) return 1e9f;
    return residual(qx, qy, m, cu, cv, cr);
  };
  float cu, cv, cr;
  const float base = side_fit(0.f, cu, cv, cr);
  float best = base;
  const float step_l = std::max(1.f, L.scale / 4);
  for (int k = 1; k <= 8; ++k) {
    const float len_l = step_l * static_cast<float>(k);
    if (len_l > 0.6f * L.bw()) break;
    const float e = side_fit(len_l, cu, cv, cr);
    if (e < 0.7f * best && e < 0.7f * base && L.plausible(cu, cv, cr)) {
      best = e;
      L.u = cu, L.v = cv, L.r = cr, L.rms = e, L.blur = len_l;
      L.fitted = true;
    }
  }
}

bool BallDetector::shape_ok(Look& L, const BallParams& p) const noexcept {
  const float bw = L.bw(), bh = L.bh(), hs = 0.5f * static_cast<float>(L.s);
  // Round, or its lit upper half: not a flat streak (a disc lying on the floor far away, a line's
  // rim, a motion-blurred sliver of colour).
  // A ball a few pixels across shows its lit cap as a row or two as wide as the ball: its height is
  // known to a pixel only.
  const bool tiny = ground_ && L.re < p.tiny_radius_px;
  if ((tiny ? bh + 1.f : bh) < p.min_aspect * (bw - L.blur)) return false;
  // One pixel pair on one row: a chroma speck's footprint (one chroma sample).
  if (bh < 1.5f && (static_cast<int>(L.X(L.bi1)) >> 1) == (static_cast<int>(L.X(L.bi0)) >> 1)) return false;
  if (!L.fitted) {
    // Too few silhouette points (a tiny ball): its box, the lit top and the full width.
    L.r = 0.5f * bw;
    L.u = 0.5f * (L.X(L.bi0) + L.X(L.bi1));
    L.v = L.Y(L.bj0) - hs + L.r;
    L.rms = 0.f;
    // A one-row speck (a chroma speck is one pixel pair), unless a tiny ball's cap.
    if (bh < 1.5f && !(tiny && bw >= 1.5f * L.re)) return false;
  }
  if (ground_) {
    // At the fitted centre (the component's is the lit part's).
    const bool inside = L.u >= 0 && L.v >= 0 && L.u < static_cast<float>(w_) && L.v < static_cast<float>(h_);
    const float re2 = inside ? table_radius(L.u, L.v) : 0.f;
    if (re2 > 0) L.re = re2;
  } else {
    L.re = L.r;
  }
  const float r = L.r, re = L.re;
  // The rim loses its colour (darker, blended with the carpet by chroma subsampling): about
  // 0.6 px of radius whatever the size, which matters for small balls only; twice that in a frame
  // classified in 2x2 blocks (each block also averages the rim with the carpet beside it).
  const float rim = blocks_ ? 1.2f : 0.6f;
  L.q = (r + rim) / re;
  if (ground_ && (L.q < p.min_size_ratio || L.q > p.max_size_ratio)) return false;
  const float free_lo = std::max(p.min_radius_px, p.free_min_radius * static_cast<float>(h_));
  if (!ground_ && (r < 0.8f * free_lo || r > p.free_max_radius * static_cast<float>(h_))) return false;
  // Enough of it: its ball-coloured area against the disc a ball has here (a chroma speck, or a
  // highlight's rim, is a few pixels where a ball would have dozens).
  const float fs = static_cast<float>(L.s);
  const float re_in = std::max(0.5f, re - rim);  // less the rim
  const float area_ratio = static_cast<float>(L.count) * fs * fs / (kPi * re_in * re_in);
  if (ground_ && area_ratio < p.min_area_ratio) return false;
  L.round = std::max(0.f, L.rms - 0.6f) / r;  // points are exact to about a pixel
  return L.round <= p.max_roundness;
}

float BallDetector::lit_modulus(const std::uint8_t* pair) const noexcept {
  // Shading scales a surface's Y - 16 and its M together, so M at the ball class's middle
  // brightness is what a pixel's colour depth is judged on (a ball in a robot's shadow is as deep
  // as a lit one; the pale hall floor stays pale). At most doubled: in the dark, noise is all the
  // chroma there is.
  const YmpRange* br = table_->region(table_->ball_class());
  const float m = table_->modulus(pair[1], pair[3]);
  if (!br) return m;
  const ColourRange from = table_->frame_range(), to = table_->calibration_range();
  const float y = 0.5f * static_cast<float>(capture::convert_y(pair[0], from, to) + capture::convert_y(pair[2], from, to));
  const float ref = static_cast<float>(0.5 * (br->y_min + br->y_max)) - 16.f;
  return m * ref / std::clamp(y - 16.f, 0.5f * ref, 2.f * ref);
}

void BallDetector::disc_fill(const ImageView& f, Look& L, float& fill, float& inner) const noexcept {
  // Fill of the lit half and carpet inside the disc, on the fine samples.
  const std::uint8_t* fine = fine_.data();
  const float u = L.u, v = L.v, r = L.r;
  int top_n = 0, top_ball = 0, all_n = 0, all_ball = 0, in_n = 0, in_field = 0;
  L.m_n = 0;
  // Carpet inside the disc (not white: a highlight), less the rim, whose pixel pairs blend ball and
  // carpet chroma.
  const float r_in = std::max(0.f, 0.8f * r - 0.6f);
  const bool mixes = grows_mixes(L);
  const bool mix_fill = blocks_ || mixes;  // (not a tiny ball's in a clean frame: a speck's)
  // Only the samples of the blob's box and the disc's (a sample more each way) can count.
  const float reach = 0.9f * r + static_cast<float>(L.s);
  auto span = [&](float c, int first, int n, int b0, int b1, int& lo, int& hi) {
    const float a = std::floor((c - reach - static_cast<float>(first)) / static_cast<float>(L.s));
    const float b = std::ceil((c + reach - static_cast<float>(first)) / static_cast<float>(L.s));
    lo = std::max(0, std::min(b0, a > 0 ? static_cast<int>(a) : 0));
    hi = std::min(n - 1, std::max(b1, b < static_cast<float>(n) ? static_cast<int>(b) : n - 1));
  };
  int j0, j1, i0, i1;
  span(v, L.wy0, L.ny, L.bj0, L.bj1, j0, j1);
  span(u, L.wx0, L.nx, L.bi0, L.bi1, i0, i1);
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const std::uint8_t code = fine[j * L.nx + i];
      if (masked(code)) continue;
      const float dx = L.X(i) - u, dy = L.Y(j) - v, d2 = dx * dx + dy * dy;
      const bool ball = code == kBallPx || code == kBlob || (code == kMixPx && mix_fill);
      if (code == kBlob && L.m_n < 256) {
        // (Its colour depth on the ball's colour, not on the mixes with the carpet.)
        const std::uint8_t* pq = f.row(L.wy0 + j * L.s) + (static_cast<unsigned>(L.wx0 + i * L.s) >> 1) * 4;
        if (!mixes) {
          L.ms[L.m_n++] = table_->modulus(pq[1], pq[3]);
        } else if (!(table_->uv(pq[1], pq[3]) & blend_)) {
          L.ms[L.m_n++] = lit_modulus(pq);
        }
      }
      if (d2 <= 0.81f * r * r) {
        ++all_n, all_ball += ball;
        if (dy <= 0) ++top_n, top_ball += ball;
      }
      if (d2 <= r_in * r_in) ++in_n, in_field += code == kFieldPx;
    }
  // The lit (upper) half for a front camera's shadowed ball; the whole disc where the upper half is
  // out of view or the light comes from the camera's side (omni).
  const float fill_top = top_n >= 6 ? static_cast<float>(top_ball) / static_cast<float>(top_n) : 0.f;
  const float fill_all = all_n ? static_cast<float>(all_ball) / static_cast<float>(all_n) : 0.f;
  fill = std::max(fill_top, fill_all);
  inner = in_n ? static_cast<float>(in_field) / static_cast<float>(in_n) : 0.f;
}

void BallDetector::ring_look(const ImageView& f, const Look& L, ClassMask context, Ring& ring, std::uint32_t& reads) const noexcept {
  // The ring around it: much ball colour means part of something larger; carpet helps. Its
  // bottom quarter (the ball's own shadow) does not count for the carpet.
  int ring_n = 0, ring_ball = 0, ring_up = 0, ring_field = 0, ring_ctx = 0;
  const float rr = 1.35f * L.r + 1.5f;
  const RingDirs& dirs = ring_dirs();
  for (int k = 0; k < kRing; ++k) {
    const float sa = dirs.s[k], ca = dirs.c[k];
    const float ra = rr + 0.5f * L.blur * std::abs(sa);  // beyond the smear, sideways
    const int x = static_cast<int>(std::floor(L.u + ra * sa + 0.5f)), y = static_cast<int>(std::floor(L.v - rr * ca + 0.5f));
    if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
    if (!mask_.empty() && mask_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x)]) continue;
    const ClassMask m = cls(f, x, y);
    ++ring_n;
    ring_ball += (m & want_) != 0;
    ring_ctx += (m & context) != 0;
    const bool bottom = ca < -0.7071f;
    // (Carpet in shadow, or a noisy frame's carpet pixels scattered past the field class's bounds,
    // still has the carpet's hue: shade_.)
    if (!bottom) ++ring_up, ring_field += (m & kGrass) != 0 || cls_in(shade_, f, x, y) != 0;
  }
  reads += kRing;
  ring.ball = ring_n ? static_cast<float>(ring_ball) / static_cast<float>(ring_n) : 0.f;
  ring.field = ring_up ? static_cast<float>(ring_field) / static_cast<float>(ring_up) : 0.f;
  ring.context = ring_n ? static_cast<float>(ring_ctx) / static_cast<float>(ring_n) : 0.f;
}

float BallDetector::colour_score(Look& L, float min_colour_depth) const noexcept {
  // Colour strength: where in the class's chroma range its pixels sit. A ball's colour is deep
  // (even shaded); blobs of colour noise on a floor of a nearby hue sit at the range's rim. Judged
  // on its deeper half (a small or motion-blurred ball's rim blends with the carpet), except in a
  // noisy frame, where the deeper half of a noise blob is deep by the noise alone.
  const YmpRange* br = table_->region(table_->ball_class());
  if (!(br && L.m_n > 0 && br->m_max > br->m_min)) return 1.f;
  const int m_n = L.m_n, half_n = blocks_ ? 0 : m_n / 2;
  std::nth_element(L.ms, L.ms + half_n, L.ms + m_n);
  double m_sum = 0;
  for (int k = half_n; k < m_n; ++k) m_sum += L.ms[k];
  const float m_mean = static_cast<float>(m_sum / (m_n - half_n));
  const float depth = (m_mean - static_cast<float>(br->m_min)) / static_cast<float>(br->m_max - br->m_min);
  return clamp01((depth - min_colour_depth) / 0.2f);
}

bool BallDetector::analyse(const ImageView& f, const Comp& c, bool tracked, Candidate& out, std::uint32_t& reads,
                           bool& over) noexcept {
  // Where the ball was a moment ago, weaker evidence will do (a far ball is a few pixels and
  // loses half of them to a logo, a highlight or motion blur now and then).
  BallParams p = params_;
  if (tracked) {
    p.min_fill *= 0.6f;
    p.max_inner_field *= 1.5f;
    p.min_aspect *= 0.6f;
    p.max_roundness *= 1.5f;
  }
  Look L;
  if (!open_window(c, L, reads, over)) return false;
  const int seed = sample_window(f, L, reads);
  if (seed < 0) return false;
  // The blob: 8-connected ball samples from the seed.
  grow_blob(L, seed);
  // Part of something larger: the blob runs on across the window's edge (not the image's). One
  // sample there is a noisy frame's speck that the blob reached.
  const bool leak = (L.edge[0] >= 2 && L.wx0 > 0) || (L.edge[1] >= 2 && L.wx1 < w_ - 1) || (L.edge[2] >= 2 && L.wy0 > 0) ||
                    (L.edge[3] >= 2 && L.wy1 < h_ - 1);
  silhouette(f, L, reads);
  fit_ball(L);
  if (!shape_ok(L, p) || !in_range(L.u, L.v)) return false;
  float fill, inner;
  disc_fill(f, L, fill, inner);
  if (fill < p.min_fill || inner > p.max_inner_field) return false;
  // What a ball lies among: carpet and lines; robots and goals next to it are fine too (a ball
  // being dribbled, in a goal), the hall floor beyond the carpet is not.
  const ClassMask context = static_cast<ClassMask>((kGrass | bit(ColourClass::obstacle) | bit(ColourClass::blue) | bit(ColourClass::yellow)) & ~want_);
  Ring ring;
  ring_look(f, L, context, ring, reads);
  if (ring.ball > p.max_ring_ball || ring.field < p.min_ring_floor) return false;
  // Where it stands: a ball lies on the carpet.
  const float re = L.re, r = L.r;
  if (ground_ && !stands_on_floor(f, L.u, L.v + std::max(r, re), std::max(r, re), context, p.stand_gap_m, reads)) return false;
  // Colour depth tells a ball from noise blobs on a floor of a nearby hue, which are small; a
  // ball a few times a speck's size needs less of it (a motion-blurred ball's chroma is spread
  // into the carpet's).
  const bool large = re >= 2 * p.tiny_radius_px;
  const float s_colour = colour_score(L, large ? 0.5f * p.min_colour_depth : p.min_colour_depth);
  const float lq = std::log(L.q);
  // A 2 px ball's size is known to a pixel (to a block in a noisy frame), not to 25 %.
  const float sigma = 0.22f + (blocks_ ? 1.2f : 0.6f) / re;
  const float s_size = ground_ ? std::exp(-lq * lq / (2 * sigma * sigma)) : 1.f;
  // (Tracked: as much rounder a silhouette as the gate is looser; a ball on a line in a noisy frame
  // has a ragged one.)
  const float round_scale = tracked ? 0.225f : 0.15f;
  const float s_round = std::exp(-(L.round / round_scale) * (L.round / round_scale));
  const float s_fill = clamp01((fill - 0.3f) / 0.4f);
  const float s_in = 1.f - clamp01(inner / 0.4f);
  // (A ball only a few pixels across has no shape to judge: it must lie where a ball lies.)
  const float s_ring = clamp01(1.f - (ring.ball - 0.15f) / 0.4f) * (0.55f + 0.45f * clamp01((ring.field + 0.5f * ring.context) / 0.35f));
  out.score = s_size * s_round * s_fill * s_in * s_ring * s_colour * (leak ? 0.5f : 1.f);
  out.u = L.u;
  out.v = L.v;
  out.r = r;
  out.expected = re;
  out.area = static_cast<std::uint32_t>(L.count) * static_cast<std::uint32_t>(L.s * L.s);
  return true;
}

ClassMask BallDetector::strip_class(const ImageView& f, int x0, int x1, int y, bool shade, std::uint32_t& reads) const noexcept {
  const int p0 = std::max(0, x0) >> 1, p1 = std::min(w_ - 1, x1) >> 1;
  const int stride = std::max(1, (p1 - p0 + kStripPairs) / kStripPairs);
  unsigned sy = 0, su = 0, sv = 0, n = 0;
  for (const int yy : {y, y + 1 < h_ ? y + 1 : y}) {
    const std::uint8_t* row = f.row(yy);
    for (int q = p0; q <= p1; q += stride, ++n) {
      const std::uint8_t* px = row + static_cast<unsigned>(q) * 4;
      sy += static_cast<unsigned>(px[0] + px[2]), su += px[1], sv += px[3];
    }
  }
  reads += 2 * n;
  const auto my = static_cast<std::uint8_t>((sy + n) / (2 * n)), mu = static_cast<std::uint8_t>((su + n / 2) / n),
             mv = static_cast<std::uint8_t>((sv + n / 2) / n);
  return static_cast<ClassMask>(table_->classify(my, mu, mv) | (shade ? shade_.classify(my, mu, mv) : 0));
}

bool BallDetector::stands_on_floor(const ImageView& f, float u, float foot_v, float rb, ClassMask context, float gap_m,
                                   std::uint32_t& reads) const noexcept {
  // Down from its foot (the lowest point of the larger of the fitted and the expected circle: the
  // fitted one sits high when the dark underside is not ball-coloured) carpet, a line, a robot or a
  // goal must come within gap_m on the floor: past its dark underside and its shadow, not beyond
  // the hall floor behind the carpet's edge (metres, from the ground model: the same at any
  // resolution). The carpet is judged on the mean colour of a strip as wide as the ball (and of
  // its halves, for a line's edge), so sensor noise that scatters single pixels out of the carpet
  // class averages out. Off the image, or our own robot right under it (being dribbled): no say.
  GroundPos g0;
  if (foot_v + 1 >= static_cast<float>(h_) || !ground_->to_ground(u, foot_v, 0.f, g0)) return true;
  const float d0 = len(g0.x, g0.y);
  const int xc = static_cast<int>(std::lround(u)), half = std::max(1, static_cast<int>(std::lround(0.6f * rb)));
  if (xc < 0 || xc >= w_) return true;
  const int x0 = std::max(0, xc - half), x1 = std::min(w_ - 1, xc + half);
  const int y_first = static_cast<int>(std::ceil(foot_v)), min_rows = 2 + static_cast<int>(0.3f * rb);
  const int step = std::max(1, static_cast<int>(rb / 4));
  for (int y = y_first, k = 0; y < h_ && k < kStandRows; y += step, ++k) {
    if (!mask_.empty() && mask_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(xc)]) return true;
    GroundPos g;
    // (At least a couple of rows: far away a row spans more than the gap.)
    if (y - y_first > min_rows && ground_->to_ground(static_cast<float>(xc), static_cast<float>(y), 0.f, g) &&
        std::abs(d0 - len(g.x, g.y)) > gap_m)
      return false;
    if ((strip_class(f, x0, x1, y, true, reads) & context) || (strip_class(f, x0, xc, y, false, reads) & context) ||
        (strip_class(f, xc, x1, y, false, reads) & context))
      return true;
  }
  return false;
}

int BallDetector::select_candidates(int n) noexcept {
  // Best pre-scores first, but tiny candidates (a few pixels: far away, or specks of colour noise
  // on the hall floor beyond the carpet, which a noisy frame has by the hundred) get at most half
  // of the fine looks while larger ones wait: a near ball must not lose its look to specks.
  const int k_max = std::min(n, params_.max_candidates);
  auto by_pre = [this](int a, int b) { return comps_[static_cast<std::size_t>(a)].pre > comps_[static_cast<std::size_t>(b)].pre; };
  const auto first = order_.begin(), last = order_.begin() + n;
  const auto mid = std::partition(first, last, [this](int i) { return !comps_[static_cast<std::size_t>(i)].tiny; });
  const int n_big = static_cast<int>(mid - first), n_tiny = n - n_big;
  const int k_big = std::min(n_big, std::max(k_max / 2, k_max - n_tiny)), k_tiny = std::min(n_tiny, k_max - k_big);
  std::partial_sort(first, first + k_big, mid, by_pre);
  std::partial_sort(mid, mid + k_tiny, last, by_pre);
  std::rotate(first + k_big, mid, mid + k_tiny);  // the chosen tiny ones right after the chosen large ones
  return k_big + k_tiny;
}

template <bool kBlocks>
int BallDetector::scan_row(const ImageView& f, std::size_t k, int nruns, bool& overflow) noexcept {
  const Row& g = rows_[k];
  const std::uint8_t* mrow = g.masked ? &mask_[static_cast<std::size_t>(g.y) * static_cast<std::size_t>(w_)] : nullptr;
  const std::uint8_t* row = f.row(g.y);
  const std::uint8_t* below = f.row(g.y + 1 < h_ ? g.y + 1 : g.y);
  const int cap = static_cast<int>(runs_.size());
  // Most of a row holds no pixel of the ball's colours at all: ruled out 16 bytes at a time, the
  // samples left are classified (bit p of `cand`: pixel pair p0 + p may be ball-coloured).
  std::uint64_t cand[kRowWords];
  const int p0 = g.x0 >> 1;
  const std::size_t first = static_cast<std::size_t>(p0) * 4;
  if (!ball_bits_.candidates(row + first, (kBlocks ? below : row) + first, (g.x1 >> 1) - p0 + 1, cand)) return nruns;
  int open = -1;
  for (int x = g.x0; x <= g.x1; x += g.step) {
    const int p = (x >> 1) - p0;
    const std::uint64_t word = cand[p >> 6];
    if (!((word >> (p & 63)) & 1u)) {
      open = -1;
      if (word == 0) x += (2 * (p0 + (p | 63) + 1) - x - 1) / g.step * g.step;  // on to the next word's samples
      continue;
    }
    const std::size_t off = (static_cast<std::size_t>(x) >> 1) * 4;
    const std::uint8_t* a = row + off;
    bool ball;
    if constexpr (kBlocks) {
      ball = ball_bits_.test_mean_of_pairs(a, below + off);
    } else {
      ball = ball_bits_.test(static_cast<std::uint8_t>((a[0] + a[2] + 1) >> 1), a[1], a[3]);
    }
    if (!ball || (mrow && mrow[x])) {
      open = -1;
      continue;
    }
    if (open >= 0) {
      runs_[static_cast<std::size_t>(open)].x1 = x;
    } else if (nruns < cap) {
      runs_[static_cast<std::size_t>(nruns)] = Run{static_cast<int>(k), x, x, nruns};
      open = nruns++;
    } else {
      overflow = true;
    }
  }
  return nruns;
}

void BallDetector::join_rows(std::size_t k, std::size_t kp, int nruns) noexcept {
  const Row& g = rows_[k];
  const Row& pg = rows_[kp];
  const int tol = std::max(g.step, pg.step);
  if (g.y - pg.y > static_cast<int>(k - kp + 1) * tol) return;
  int a = row_first_[kp];
  const int a_end = row_first_[kp + 1];
  for (int b = row_first_[k]; b < nruns; ++b) {
    const Run& rb = runs_[static_cast<std::size_t>(b)];
    while (a < a_end && runs_[static_cast<std::size_t>(a)].x1 + tol < rb.x0) ++a;
    for (int a2 = a; a2 < a_end && runs_[static_cast<std::size_t>(a2)].x0 <= rb.x1 + tol; ++a2) {
      const int ra = find_root(a2), rbr = find_root(b);
      if (ra != rbr) runs_[static_cast<std::size_t>(std::max(ra, rbr))].parent = std::min(ra, rbr);
    }
  }
}

int BallDetector::grid_components(const ImageView& f, std::uint32_t& reads, bool& overflow) noexcept {
  // 1. The grid: runs of ball-coloured samples per row, joined to overlapping runs of the row above.
  int nruns = 0;
  auto ahead = [&](std::size_t k) {  // the pixel pairs row k will read (and those below, in blocks)
    if (k >= rows_.size()) return;
    const Row& g = rows_[k];
    const std::size_t off = (static_cast<std::size_t>(g.x0) >> 1) * 4, n = ((static_cast<std::size_t>(g.x1) >> 1) * 4 + 4) - off;
    prefetch(f.row(g.y) + off, n);
    if (blocks_ && g.y + 1 < h_) prefetch(f.row(g.y + 1) + off, n);
  };
  ahead(0);
  for (std::size_t k = 0; k < rows_.size(); ++k) {
    const Row& g = rows_[k];
    ahead(k + 1);
    prefetch_hot_lines(k, rows_.size());
    row_first_[k] = nruns;
    nruns = blocks_ ? scan_row<true>(f, k, nruns, overflow) : scan_row<false>(f, k, nruns, overflow);
    reads += static_cast<std::uint32_t>((g.x1 - g.x0) / g.step + 1);
    // Joined to the row above, and to the one above that: in a noisy frame a ball's samples drop
    // out on a whole grid row now and then, and its halves must still make one component.
    if (k >= 1) join_rows(k, k - 1, nruns);
    if (k >= 2) join_rows(k, k - 2, nruns);
  }
  row_first_[rows_.size()] = nruns;
  // 2. Components: extent and sample rows of each root.
  for (int i = 0; i < nruns; ++i) comps_[static_cast<std::size_t>(i)].samples = 0;
  for (int i = 0; i < nruns; ++i) {
    const Run& r = runs_[static_cast<std::size_t>(i)];
    const Row& g = rows_[static_cast<std::size_t>(r.row)];
    Comp& c = comps_[static_cast<std::size_t>(find_root(i))];
    const int half = g.step / 2;
    if (c.samples == 0) {
      c = Comp{0, 0, r.x0 - half, r.x1 + half, g.y - half, g.y + half, -1, 0, false};
    }
    c.samples += (r.x1 - r.x0) / g.step + 1;
    c.x0 = std::min(c.x0, r.x0 - half), c.x1 = std::max(c.x1, r.x1 + half);
    c.y0 = std::min(c.y0, g.y - half), c.y1 = std::max(c.y1, g.y + half);
    if (c.last_row != r.row) ++c.rows, c.last_row = r.row;
  }
  return nruns;
}

int BallDetector::plausible_components(int nruns, const TrackerState& in, std::uint32_t& rejected) noexcept {
  // 3. Plausible sizes only, best first.
  int n = 0;
  for (int i = 0; i < nruns; ++i) {
    Comp& c = comps_[static_cast<std::size_t>(i)];
    if (runs_[static_cast<std::size_t>(i)].parent != i || c.samples == 0) continue;
    const float cx = 0.5f * static_cast<float>(c.x0 + c.x1), cy = 0.5f * static_cast<float>(c.y0 + c.y1);
    const float rc = 0.5f * static_cast<float>(std::max(c.x1 - c.x0, c.y1 - c.y0) + 1);
    const int ci = std::min(cells_x_ - 1, static_cast<int>(cx) / kCell), cj = std::min(cells_y_ - 1, static_cast<int>(cy) / kCell);
    const Row& g = rows_[static_cast<std::size_t>(runs_[static_cast<std::size_t>(i)].row)];
    bool ok;
    if (ground_) {
      const float re = expected_[static_cast<std::size_t>(cj * cells_x_ + ci)];
      ok = re > 0 && rc <= 2.6f * re + static_cast<float>(g.step) && rc >= 0.3f * re;
      // One grid sample on one row: a speck (a chroma speck, one pixel pair, cannot cover two samples
      // this far apart; a streak on one row is left to the fine look's shape checks).
      if (ok && re >= 2.5f && c.rows < 2 && c.samples < 2) ok = false;
      // Pre-score: the coarse size against the expected one, and the samples against those the lit
      // half of a ball there leaves on the grid (a speck of colour noise leaves one or two).
      const float n_exp = std::max(1.f, 0.5f * kPi * re * re / static_cast<float>(g.step * g.step));
      if (ok) c.pre = -std::abs(std::log(rc / re)) + 0.5f * std::log(std::min(1.f, static_cast<float>(c.samples) / n_exp));
      c.tiny = re < params_.tiny_radius_px;
    } else {
      const float lo = expected_[0], hi = params_.free_max_radius * static_cast<float>(h_);
      ok = rc >= 0.3f * lo && rc <= 1.3f * hi + static_cast<float>(g.step);
      c.pre = std::log(static_cast<float>(c.samples));
      c.tiny = false;
    }
    if (!ok) {
      ++rejected;
      continue;
    }
    if (in.known && std::hypot(cx - in.u, cy - in.v) < 3 * rc) c.pre += 0.2f;
    order_[static_cast<std::size_t>(n++)] = i;
  }
  return n;
}

bool BallDetector::fine_looks(const ImageView& f, const TrackerState& in, int k_max, Candidate& best, std::uint32_t& reads,
                              std::uint32_t& rejected, bool& over) noexcept {
  // 4. Fine looks within the pixel budget.
  bool found = false;
  for (int k = 0; k < k_max && !over; ++k) {
    const Comp& c = comps_[static_cast<std::size_t>(order_[static_cast<std::size_t>(k)])];
    Candidate cand;
    const float cx = 0.5f * static_cast<float>(c.x0 + c.x1), cy = 0.5f * static_cast<float>(c.y0 + c.y1);
    const float reach = std::max(4.f * 0.5f * static_cast<float>(std::max(c.x1 - c.x0, c.y1 - c.y0) + 1), params_.track_reach * static_cast<float>(h_));
    const bool tracked = in.known && in.misses < params_.track_frames && std::hypot(cx - in.u, cy - in.v) <= reach;
    const bool ok = analyse(f, c, tracked, cand, reads, over);
    // Tiny candidates carry little evidence: they need a higher score, easing off to min_score at
    // twice the tiny radius; tracked ones less.
    const float tiny_r = params_.tiny_radius_px, ramp = clamp01((cand.expected - tiny_r) / (0.5f * tiny_r));
    float need = params_.tiny_min_score + (params_.min_score - params_.tiny_min_score) * ramp;
    if (tracked) need *= params_.track_score;
    if (!ok || cand.score < need) {
      ++rejected;
      continue;
    }
    const bool enough = cand.score >= params_.enough_score;
    if (tracked) cand.score *= 1.1f;
    if (!found || cand.score > best.score) {
      if (found) ++rejected;
      best = cand;
      found = true;
    } else {
      ++rejected;
    }
    if (enough) break;  // the candidates left are not looked at (nor counted as rejected)
  }
  return found;
}

void BallDetector::publish(const Candidate& best, ObjectResult& res, TrackerState& next) const noexcept {
  res.found = true;
  res.u = best.u;
  res.v = best.v;
  res.area = best.area;
  const int r = std::max(1, static_cast<int>(std::lround(best.r)));
  res.bx = static_cast<std::int32_t>(std::lround(best.u)) - r;
  res.by = static_cast<std::int32_t>(std::lround(best.v)) - r;
  res.bw = res.bh = 2 * r + 1;
  res.confidence = std::min(1.f, best.score);
  if (ground_) {
    GroundPos g;
    if (ground_->to_ground(best.u, best.v, centre_height(), g)) place_on_ground(res, g);
  }
  remember_found(res, next);
}

TrackError BallDetector::find(const ImageView& f, const FrameInfo& info, const TrackerState& in, ObjectResult& res,
                              TrackerState& next) noexcept {
  if (const auto e = begin_find(f, w_, h_, info, in, res, next); e != TrackError::ok) return e;
  std::uint32_t reads = 0;
  // 0. How noisy is this frame? Noisy frames are classified in 2x2 blocks.
  noise_ = measure_noise(f, reads);
  blocks_ = noise_ >= params_.denoise_sigma;
  bool overflow = false;
  const int nruns = grid_components(f, reads, overflow);
  std::uint32_t rejected = 0;
  const int n = plausible_components(nruns, in, rejected);
  const int k_max = select_candidates(n);
  Candidate best;
  bool over = false;
  const bool found = fine_looks(f, in, k_max, best, reads, rejected, over);
  if (n > k_max) res.flags = static_cast<std::uint16_t>(res.flags | kBallCandidatesCut);
  if (overflow || over) res.flags = static_cast<std::uint16_t>(res.flags | kBallBudgetHit);
  res.pixels_visited = reads;
  res.regions_rejected = rejected;
  next.last_sequence = info.sequence;
  if (!found) {
    ++next.misses;
    if (next.misses >= params_.forget_after) next.known = false;
    return TrackError::ok;
  }
  publish(best, res, next);
  return TrackError::ok;
}

}  // namespace reflex::vision
