// Region-growing tracker: ring-ordered candidate search, BFS expansion, per-object validation.
#include "linux_side/vision/region_tracker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace reflex::vision {

const char* to_string(TrackError e) noexcept {
  switch (e) {
    case TrackError::ok: return "ok";
    case TrackError::bad_frame: return "empty or inconsistent frame";
    case TrackError::bad_format: return "unsupported pixel format (trackers read YUYV)";
    case TrackError::wrong_size: return "frame size differs from the tracker's";
    case TrackError::truncated: return "frame buffer shorter than the image";
  }
  return "?";
}

TrackError check_frame(const ImageView& f, int width, int height) noexcept {
  if (f.format != PixelFormat::yuyv) return TrackError::bad_format;
  if (f.width != width || f.height != height) return TrackError::wrong_size;
  switch (f.check()) {
    case ImageError::ok: return TrackError::ok;
    case ImageError::truncated: return TrackError::truncated;
    case ImageError::bad_format: return TrackError::bad_format;
    case ImageError::bad_size: return TrackError::wrong_size;
    default: return TrackError::bad_frame;
  }
}

void place_on_ground(ObjectResult& res, const GroundPos& g) noexcept {
  res.on_ground = true;
  res.ground = g;
  res.distance_m = std::sqrt(g.x * g.x + g.y * g.y);
}

TrackError begin_find(const ImageView& f, int width, int height, const FrameInfo& info, const TrackerState& in,
                      ObjectResult& res, TrackerState& next) noexcept {
  res = ObjectResult{};
  res.frame = info;
  next = in;
  return check_frame(f, width, height);
}

void remember_found(const ObjectResult& res, TrackerState& next) noexcept {
  next.known = true;
  next.u = res.u;
  next.v = res.v;
  next.misses = 0;
}

namespace {
// estimate_noise()'s one body; is_carpet(y, u, v) says whether a pair's colour is carpet.
template <class IsCarpet>
float noise_at(const ImageView& f, const IsCarpet& is_carpet, std::span<const std::uint32_t> points, std::uint32_t& reads) noexcept {
  // An allocation-free median. Four histograms, point k in hist[k % 4]: most points fall in the
  // same few bins, and one histogram would make each count wait for the one before.
  std::array<std::array<std::uint16_t, 64>, 4> hist{};
  int n = 0;
  const PointDecoder at(f.width);
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::uint8_t* q = at.pair(f, points[k]);
    // Counted without a branch: carpet or not is a coin toss from point to point in most frames.
    const int in = is_carpet(q[0], q[1], q[3]) ? 1 : 0;
    auto& bin = hist[k & 3][static_cast<std::size_t>(std::min(63, std::abs(static_cast<int>(q[0]) - static_cast<int>(q[2]))))];
    bin = static_cast<std::uint16_t>(bin + in);
    n += in;
  }
  reads += static_cast<std::uint32_t>(points.size());
  if (n < 16) return 0.f;
  int acc = 0;
  for (std::size_t d = 0; d < 64; ++d)
    if ((acc += hist[0][d] + hist[1][d] + hist[2][d] + hist[3][d]) * 2 >= n) return (static_cast<float>(d) + 0.5f) / 0.954f;
  return 64.f;
}
}  // namespace

float estimate_noise(const ImageView& f, const ColourTable& table, std::span<const std::uint32_t> points, std::uint32_t& reads) noexcept {
  const ClassMask field = bit(ColourClass::field);
  return noise_at(f, [&](std::uint8_t y, std::uint8_t u, std::uint8_t v) { return (table.classify(y, u, v) & field) != 0; }, points, reads);
}

float estimate_noise(const ImageView& f, const ClassBits& carpet, std::span<const std::uint32_t> points, std::uint32_t& reads) noexcept {
  return noise_at(f, [&](std::uint8_t y, std::uint8_t u, std::uint8_t v) { return carpet.test(y, u, v); }, points, reads);
}

bool region_params_for(std::string_view kind, RegionParams& p) {
  const ClassMask grass = static_cast<ClassMask>(bit(ColourClass::field) | bit(ColourClass::line));
  p = RegionParams{};
  p.kind = std::string(kind);
  if (kind == "blue_goal" || kind == "yellow_goal") {
    p.target = kind == "blue_goal" ? ColourClass::blue : ColourClass::yellow;
    p.candidate_step = 4;
    p.min_area = 60;
    p.forbid_surround = bit(ColourClass::ball);
    p.max_forbidden = 0.2f;
    p.max_aspect = 1.5f;  // goals are wide (2 m x 1 m), only near-edge views are taller
    p.min_fill = 0.3f;
    // A goal stands on the field; its keeper (a robot) often stands in front of it.
    p.touch_below = static_cast<ClassMask>(grass | bit(ColourClass::obstacle));
    p.min_touch_below = 0.4f;
    p.min_width_m = 0.6f;
    p.anchor = RegionParams::Anchor::bottom_centre;
    p.blocks_sigma = 6.f;
    p.coarse_sigma = 11.f;  // 4x4
    return true;
  }
  if (kind == "blue_post" || kind == "yellow_post") {
    p.target = kind == "blue_post" ? ColourClass::blue : ColourClass::yellow;
    p.candidate_step = 2;
    p.min_area = 10;
    // Tall and thin, but seen through a distorting lens: slanted, so its box is wide and sparse.
    // Thinness is height over mean row width (= height^2 / area).
    p.min_aspect = 1.5f;
    p.min_fill = 0.15f;
    p.min_elongation = 2.5f;
    p.min_height_px = 8;  // a 1 m post 15 m away is ~10 px tall at 320x240
    // The blended rim of an orange ball on green is yellowish and can look like a thin post.
    p.forbid_surround = bit(ColourClass::ball);
    p.max_forbidden = 0.05f;
    p.anchor = RegionParams::Anchor::bottom_centre;
    p.blocks_sigma = 6.f;
    p.coarse_sigma = 11.f;  // 2x4: a post is upright and 2-6 px wide
    p.coarse_w = 2;
    // 2-6 px wide: under a turn's motion blur it is a blend with the floor or wall behind it.
    // Up to sigma 9 (2x2 means: chroma noise under 5 levels), where the hall floor's M ~15 stays
    // below the faint colours' floor of 24; a sigma-16 frame estimated at 9-10 had a post of floor.
    p.faint_share = 0.5f;
    p.faint_sigma = 9.f;
    return true;
  }
  return false;
}

struct RegionTracker::Region {
  std::uint32_t area = 0;
  std::int64_t sx = 0, sy = 0;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::uint32_t border = 0, border_known = 0, border_ok = 0;  // outside samples / classified / in `surround`
  std::uint32_t border_must = 0;                              // in `must_surround`
  std::uint32_t border_forbidden = 0;                         // in `forbid_surround`
  std::uint32_t below = 0, below_ok = 0;    // lower-border neighbours / those in `touch_below`
  std::uint32_t reads = 0;
};

RegionTracker::RegionTracker(const RegionParams& p, int w, int h, const ColourTable& t, const GroundModel* g)
    : params_(p), w_(w), h_(h), table_(&t), geo_(g), want_(bit(p.target)),
      visited_(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0),
      queue_(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0), coarse_cols_((w + p.coarse_w - 1) / p.coarse_w),
      coarse_epoch_(p.coarse_sigma > 0 ? static_cast<std::size_t>(coarse_cols_) * static_cast<std::size_t>((h + p.coarse_h - 1) / p.coarse_h) : 0, 0),
      coarse_mask_(coarse_epoch_.size(), 0) {
  // Noise sample points: a 24 x 16 lattice of pixel pairs over the lower two thirds (the carpet).
  for (int j = 0; j < 16; ++j)
    for (int i = 0; i < 24; ++i)
      noise_pts_.push_back(static_cast<std::uint32_t>((h / 3 + (h - 1 - h / 3) * j / 15) * w + (((w - 2) * i / 23) & ~1)));
}

Result<std::unique_ptr<RegionTracker>> RegionTracker::create(const RegionParams& p, int width, int height,
                                                             const ColourTable& table, const GroundModel* geometry) {
  if (width <= 0 || height <= 0 || width % 2 != 0 || width > 4096 || height > 4096)
    return fail(Errc::invalid_argument, "tracker " + p.kind + ": frame size " + std::to_string(width) + "x" +
                                            std::to_string(height) + " must be positive, even in width, <= 4096");
  if (p.candidate_step < 1 || p.candidate_step > 64)
    return fail(Errc::invalid_argument, "tracker " + p.kind + ": candidate_step " + std::to_string(p.candidate_step) + " must be in [1, 64]");
  if (p.min_area > p.max_area) return fail(Errc::invalid_argument, "tracker " + p.kind + ": min_area > max_area");
  if ((p.coarse_w != 2 && p.coarse_w != 4) || (p.coarse_h != 2 && p.coarse_h != 4))
    return fail(Errc::invalid_argument, "tracker " + p.kind + ": coarse blocks must be 2 or 4 pixels wide and tall");
  // Pixel counts are for 320x240: scale them to this frame size.
  RegionParams q = p;
  const double k = width / 320.0;
  q.candidate_step = std::clamp(static_cast<int>(std::lround(p.candidate_step * k)), 1, 64);
  q.min_area = static_cast<std::uint32_t>(std::max(1.0, std::round(p.min_area * k * k)));
  q.min_height_px = static_cast<int>(std::lround(p.min_height_px * k));
  if (!(p.faint_share >= 0 && p.faint_share < 1))
    return fail(Errc::invalid_argument, "tracker " + p.kind + ": faint_share must be in [0, 1)");
  std::unique_ptr<RegionTracker> t(new RegionTracker(q, width, height, table, geometry));
  t->make_faint_table();
  return t;
}

void RegionTracker::make_faint_table() {
  const YmpRange* own = table_->region(params_.target);
  if (params_.faint_share <= 0 || !own) return;
  const double s = params_.faint_share;
  constexpr double kHueMargin = 4;  // degrees: the hue of a blend with a near-grey background
  // Below this M a pixel's hue under sensor noise is no longer its object's (twice the calibration
  // tool's achromatic threshold): the hall floor, walls and the grey of people's clothes.
  constexpr double kMinHueM = 24;
  YmpRange r = *own;
  r.m_max = own->m_min;
  r.m_min = std::max(s * own->m_min, kMinHueM);
  if (r.m_min >= r.m_max) return;
  r.y_min = 16 + s * (own->y_min - 16);
  const double width = own->p_to >= own->p_from ? own->p_to - own->p_from : own->p_to + 360 - own->p_from;
  if (width < 360 - 2 * kHueMargin) {
    r.p_from = std::fmod(own->p_from - kHueMargin + 360, 360);
    r.p_to = std::fmod(own->p_to + kHueMargin, 360);
  }
  own_ = *table_;
  const ClassMask faint = own_.add_on_free_class(r);
  if (!faint) return;
  table_ = &own_;
  want_ = static_cast<ClassMask>(want_ | faint);
}

namespace {
constexpr int kSurroundGap = 2;  // surroundings are sampled this many pixels beyond the border
}  // namespace

ClassMask RegionTracker::mask_at(const ImageView& f, int x, int y) const noexcept {
  if (blocks_ == Blocks::pixels) return table_->at(f.row(y), x);
  if (blocks_ == Blocks::coarse) return coarse_at(f, x, y);
  // The 2x2 block's mean: this pair and the one in the block's other row.
  const std::size_t off = (static_cast<std::size_t>(x) >> 1) * 4;
  return table_->mean_of_pairs(f.row(y) + off, f.row((y ^ 1) < h_ ? (y ^ 1) : y) + off);
}

ClassMask RegionTracker::coarse_at(const ImageView& f, int x, int y) const noexcept {
  const int bw = params_.coarse_w, bh = params_.coarse_h;
  const std::size_t b = static_cast<std::size_t>(y / bh) * static_cast<std::size_t>(coarse_cols_) + static_cast<std::size_t>(x / bw);
  if (coarse_epoch_[b] == epoch_) return coarse_mask_[b];
  // Sum the block's pixels: its YUYV pairs inside the frame in each of its rows inside the frame.
  const int x0 = x - x % bw, y0 = y - y % bh, y1 = std::min(y0 + bh, h_);
  const int pairs = std::min(bw, w_ - x0) / 2;
  unsigned sy = 0, su = 0, sv = 0, n = 0;
  for (int yy = y0; yy < y1; ++yy) {
    const std::uint8_t* p = f.row(yy) + (static_cast<std::size_t>(x0) >> 1) * 4;
    for (int k = 0; k < pairs; ++k, p += 4, ++n) {
      sy += p[0] + p[2];
      su += p[1];
      sv += p[3];
    }
  }
  const ClassMask m = table_->classify(static_cast<std::uint8_t>((sy + n) / (2 * n)), static_cast<std::uint8_t>((su + n / 2) / n),
                                       static_cast<std::uint8_t>((sv + n / 2) / n));
  coarse_epoch_[b] = epoch_;
  coarse_mask_[b] = m;
  return m;
}

bool RegionTracker::grow(const ImageView& f, int sx0, int sy0, Region& r) noexcept {
  const ClassMask want = wanted();
  const std::uint16_t ep = epoch_;
  std::int32_t* q = queue_.data();
  std::uint16_t* vis = visited_.data();
  std::size_t head = 0, tail = 0;
  const std::int32_t seed = sy0 * w_ + sx0;
  vis[seed] = ep;
  q[tail++] = seed;
  r.x0 = r.x1 = sx0;
  r.y0 = r.y1 = sy0;
  const ClassMask sur = params_.surround, below = params_.touch_below, must = params_.must_surround;
  const ClassMask forbid = params_.forbid_surround;
  // With coarse block means the neighbour's block is a blend of both sides: look two blocks out.
  const bool coarse = blocks_ == Blocks::coarse;
  const int gap_x = coarse ? 2 * params_.coarse_w : kSurroundGap, gap_y = coarse ? 2 * params_.coarse_h : kSurroundGap;
  while (head < tail) {
    const std::int32_t idx = q[head++];
    const int x = idx % w_, y = idx / w_;
    ++r.area;
    r.sx += x;
    r.sy += y;
    r.x0 = std::min(r.x0, x); r.x1 = std::max(r.x1, x);
    r.y0 = std::min(r.y0, y); r.y1 = std::max(r.y1, y);
    // 8-connected growth (thin slanted posts are only 8-connected); the surroundings are judged
    // along the 4 axis directions (k < 4: left, right, up, down).
    const int nx[8] = {x - 1, x + 1, x, x, x - 1, x + 1, x - 1, x + 1};
    const int ny[8] = {y, y, y - 1, y + 1, y - 1, y - 1, y + 1, y + 1};
    for (int k = 0; k < 8; ++k) {
      if (nx[k] < 0 || nx[k] >= w_ || ny[k] < 0 || ny[k] >= h_) continue;  // image edge: neither in nor out
      const std::int32_t n = ny[k] * w_ + nx[k];
      if (vis[n] == ep) continue;
      ++r.reads;
      const ClassMask m = mask_at(f, nx[k], ny[k]);
      if (m & want) {
        vis[n] = ep;
        q[tail++] = n;  // each pixel enters once (marked on push): tail <= w*h
      } else if (k < 4 && (sur || below || must || forbid)) {
        // Judge the surroundings a few pixels further out: the ring next to a region has blended
        // chroma (4:2:2 subsampling, lens blur) and belongs to neither colour.
        const int ox = nx[k] + gap_x * (nx[k] - x), oy = ny[k] + gap_y * (ny[k] - y);
        if (ox < 0 || ox >= w_ || oy < 0 || oy >= h_) continue;
        ++r.reads;
        const ClassMask o = mask_at(f, ox, oy);
        if (o & want) continue;  // the region again (a concavity): neither in nor out
        ++r.border;
        if (o) ++r.border_known;
        if (o & sur) ++r.border_ok;
        if (o & must) ++r.border_must;
        if (o & forbid) ++r.border_forbidden;
        if (k == 3) {
          ++r.below;
          // In coarse blocks a goal line under the goal blends with the carpet: one block further.
          const int oy2 = oy + params_.coarse_h;
          if ((o & below) || (coarse && oy2 < h_ && (mask_at(f, ox, oy2) & below))) ++r.below_ok;
        }
      }
    }
  }
  return true;
}

bool RegionTracker::validate(const Region& r, float& confidence) const noexcept {
  const auto& p = params_;
  if (r.area < p.min_area || r.area > p.max_area) return false;
  const float bw = static_cast<float>(r.x1 - r.x0 + 1), bh = static_cast<float>(r.y1 - r.y0 + 1);
  const float aspect = bh / bw;
  // A region cut by the image edge has lost its shape: its aspect says nothing.
  const bool cut = p.aspect_free_when_cut && (r.x0 == 0 || r.y0 == 0 || r.x1 == w_ - 1 || r.y1 == h_ - 1);
  if (!cut && (aspect < p.min_aspect || aspect > p.max_aspect)) return false;
  const float fill = static_cast<float>(r.area) / (bw * bh);
  if (fill < p.min_fill) return false;
  float sur = 1.f, bel = 1.f;
  if (p.surround) {
    // Of the classified surroundings, the share in `surround`; unclassified ones (the hall floor
    // beyond the carpet, shadows) neither help nor hurt, but some `surround` must be there.
    sur = r.border_known ? static_cast<float>(r.border_ok) / static_cast<float>(r.border_known) : 0.f;
    if (sur < p.min_surround) return false;
    if (static_cast<float>(r.border_must) < p.min_must * static_cast<float>(r.border)) return false;
  }
  if (p.forbid_surround && static_cast<float>(r.border_forbidden) > p.max_forbidden * static_cast<float>(r.border)) return false;
  if (bh < static_cast<float>(p.min_height_px)) return false;
  if (p.min_elongation > 0 && bh * bh < p.min_elongation * static_cast<float>(r.area)) return false;
  if (p.touch_below) {
    bel = r.below ? static_cast<float>(r.below_ok) / static_cast<float>(r.below) : 0.f;
    if (bel < p.min_touch_below) return false;
  }
  if (p.min_width_m > 0 && geo_) {
    GroundPos a, b;
    const float foot = static_cast<float>(r.y1) + 0.5f;
    if (geo_->to_ground(static_cast<float>(r.x0) - 0.5f, foot, 0.f, a) && geo_->to_ground(static_cast<float>(r.x1) + 0.5f, foot, 0.f, b) &&
        std::hypot(a.x - b.x, a.y - b.y) < p.min_width_m)
      return false;
  }
  // Confidence: how far above the validation floor the region is, and how large it is.
  const float size = std::min(1.f, static_cast<float>(r.area) / static_cast<float>(4 * std::max<std::uint32_t>(p.min_area, 1)));
  confidence = std::clamp(0.4f * sur * bel + 0.3f * std::min(1.f, fill / 0.78f) + 0.3f * size, 0.f, 1.f);
  return true;
}

TrackError RegionTracker::track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept {
  out.lines.n_points = out.lines.n_lines = 0;
  out.obstacles.n_sectors = 0;
  return find(frame, info, in, out.object, out.state);
}

bool RegionTracker::spiral(const ImageView& f, const TrackerState& in, Region& best, float& conf, std::uint32_t& reads,
                           std::uint32_t& rejected) noexcept {
  const int s = params_.candidate_step;
  const int gw = (w_ + s - 1) / s, gh = (h_ + s - 1) / s;
  float su = static_cast<float>(w_) * 0.5f, sv = static_cast<float>(h_) * 0.5f;
  if (in.known) { su = in.u; sv = in.v; }
  const int cgx = std::clamp(static_cast<int>(su) / s, 0, gw - 1);
  const int cgy = std::clamp(static_cast<int>(sv) / s, 0, gh - 1);
  const int rmax = std::max(std::max(cgx, gw - 1 - cgx), std::max(cgy, gh - 1 - cgy));
  const ClassMask want = wanted();
  const std::uint16_t ep = epoch_;
  bool found = false;

  // A candidate pixel of the object's colour: grow its region unless already visited; true when
  // the region is valid. (The rare path; the scans below only test colours.)
  auto hit = [&](int x, int y) noexcept -> bool {
    const std::size_t idx = static_cast<std::size_t>(y) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(x);
    if (visited_[idx] == ep) return false;  // part of a region already grown (and refused)
    Region r;
    grow(f, x, y, r);
    reads += r.reads;
    if (validate(r, conf)) {
      best = r;
      return true;
    }
    ++rejected;
    return false;
  };
  const ColourTable& t = *table_;
  const bool blocks = blocks_ != Blocks::pixels;
  const std::size_t stride = static_cast<std::size_t>(f.stride);
  // Grid points gx0..gx1 of grid row gy.
  auto scan_row = [&](int gy, int gx0, int gx1) noexcept -> bool {
    const int y = gy * s;
    const std::uint8_t* row = f.row(y);
    reads += static_cast<std::uint32_t>(gx1 - gx0 + 1);
    for (int gx = gx0; gx <= gx1; ++gx) {
      const int x = gx * s;
      const std::uint8_t* pair = row + (static_cast<std::size_t>(x) >> 1) * 4;
      const ClassMask m = blocks ? mask_at(f, x, y) : static_cast<ClassMask>(t.y(pair[(x & 1) * 2]) & t.uv(pair[1], pair[3]));
      if ((m & want) && hit(x, y)) return true;
    }
    return false;
  };
  // Grid points gy0..gy1 of grid column gx.
  auto scan_col = [&](int gx, int gy0, int gy1) noexcept -> bool {
    const int x = gx * s;
    const std::size_t off = (static_cast<std::size_t>(x) >> 1) * 4;
    const int yb = (x & 1) * 2;
    reads += static_cast<std::uint32_t>(gy1 - gy0 + 1);
    const std::uint8_t* pair = f.data + static_cast<std::size_t>(gy0 * s) * stride + off;
    const std::size_t step = stride * static_cast<std::size_t>(s);
    for (int gy = gy0; gy <= gy1; ++gy, pair += step) {
      const ClassMask m = blocks ? mask_at(f, x, gy * s) : static_cast<ClassMask>(t.y(pair[yb]) & t.uv(pair[1], pair[3]));
      if ((m & want) && hit(x, gy * s)) return true;
    }
    return false;
  };

  for (int r = 0; r <= rmax && !found; ++r) {
    const int gx0 = std::max(0, cgx - r), gx1 = std::min(gw - 1, cgx + r);
    if (cgy - r >= 0) found = scan_row(cgy - r, gx0, gx1);
    if (!found && r > 0 && cgy + r < gh) found = scan_row(cgy + r, gx0, gx1);
    if (!found && r > 0) {
      const int gy0 = std::max(0, cgy - r + 1), gy1 = std::min(gh - 1, cgy + r - 1);
      if (gy0 <= gy1) {
        if (cgx - r >= 0) found = scan_col(cgx - r, gy0, gy1);
        if (!found && cgx + r < gw) found = scan_col(cgx + r, gy0, gy1);
      }
    }
  }
  return found;
}

void RegionTracker::publish(const Region& best, float conf, ObjectResult& res, TrackerState& next) const noexcept {
  res.found = true;
  res.area = best.area;
  res.u = static_cast<float>(static_cast<double>(best.sx) / best.area);
  res.v = static_cast<float>(static_cast<double>(best.sy) / best.area);
  res.bx = best.x0;
  res.by = best.y0;
  res.bw = best.x1 - best.x0 + 1;
  res.bh = best.y1 - best.y0 + 1;
  res.confidence = conf;
  if (geo_) {
    GroundPos g;
    bool ok = false;
    if (params_.anchor == RegionParams::Anchor::centroid)
      ok = geo_->to_ground(res.u, res.v, params_.anchor_height_m, g);
    else
      ok = geo_->to_ground(static_cast<float>(best.x0 + best.x1) * 0.5f, static_cast<float>(best.y1) + 0.5f, 0.f, g);
    if (ok) place_on_ground(res, g);
  }
  remember_found(res, next);
}

TrackError RegionTracker::find(const ImageView& f, const FrameInfo& info, const TrackerState& in, ObjectResult& res,
                               TrackerState& next) noexcept {
  if (const auto e = begin_find(f, w_, h_, info, in, res, next); e != TrackError::ok) return e;
  if (++epoch_ == 0) {  // wrapped: clear once every 65535 calls
    std::fill(visited_.begin(), visited_.end(), std::uint16_t{0});
    std::fill(coarse_epoch_.begin(), coarse_epoch_.end(), std::uint16_t{0});
    epoch_ = 1;
  }
  std::uint32_t reads = 0, rejected = 0;
  blocks_ = Blocks::pixels;
  faint_ = true;
  if (params_.blocks_sigma > 0 || params_.coarse_sigma > 0) {
    const float noise = estimate_noise(f, *table_, noise_pts_, reads);
    if (params_.coarse_sigma > 0 && noise >= params_.coarse_sigma) blocks_ = Blocks::coarse;
    else if (params_.blocks_sigma > 0 && noise >= params_.blocks_sigma) blocks_ = Blocks::two;
    faint_ = noise < params_.faint_sigma;
  }
  Region best;
  float conf = 0;
  const bool found = spiral(f, in, best, conf, reads, rejected);
  res.pixels_visited = reads;
  res.regions_rejected = rejected;
  if (!found) {
    ++next.misses;
    if (next.misses >= params_.forget_after) next.known = false;
    next.last_sequence = info.sequence;
    return TrackError::ok;
  }
  publish(best, conf, res, next);
  next.last_sequence = info.sequence;
  return TrackError::ok;
}

}  // namespace reflex::vision
