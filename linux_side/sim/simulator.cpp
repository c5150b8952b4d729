// Rendering. Design note: every camera reads its rays (front) or floor points (omni) from the one
// image-to-ground model (geometry::GroundModel, built at create()), and keeps 16x16-pixel tiles
// with a bounding cone (front) or a floor box (omni) for culling. A frame is rendered in passes
// over per-pixel channels — surface label, shade (lighting, shadows, texture), specular (blend
// towards white), hue shift (carpet variation) — then one colour pass turns them into YUYV with
// the camera effects (gain, white balance, blur, noise, chroma specks, colour range) and counts
// every object's visible pixels for the ground truth. All buffers are sized in create().
#include "linux_side/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <vector>

#include "linux_side/sim/field_map.hpp"
#include "linux_side/sim/world.hpp"

namespace reflex::sim {
namespace {

using geometry::CameraModel;
using geometry::GroundModel;
using geometry::GroundPoint;
using geometry::GroundPos;
using geometry::ImagePoint;
using geometry::RayF;
using geometry::Vec3;

constexpr double kPi = 3.14159265358979323846;
constexpr int kTile = 16;
constexpr int kClutterColours = 8;
constexpr int kUnity = 1024;  // shade and gain: 1024 = 1.0

// Surface labels of a pixel. Objects follow kLabelObject0 in FrameTruth order.
enum : std::uint8_t {
  kLabelFloor,
  kLabelCarpet,
  kLabelLine,
  kLabelBackground,
  kLabelSelf,     // our robot's body (omni centre)
  kLabelBumper,   // our robot's bumper (bottom of the front image)
  kLabelSupport,  // the omni mirror's supports
  kLabelClutter0,
  kLabelObject0 = kLabelClutter0 + kClutterColours
};
constexpr int kLabels = kLabelObject0 + kMaxObjects;

struct Rgb {
  double r, g, b;
};
struct Yuv {
  float y, u, v;
};

// BT.601 studio range, what webcams deliver and what OpenCV's YUYV->BGR conversion expects.
constexpr Yuv from_rgb(Rgb c) {
  return Yuv{static_cast<float>(16 + (65.481 * c.r + 128.553 * c.g + 24.966 * c.b) / 255),
             static_cast<float>(128 + (-37.797 * c.r - 74.203 * c.g + 112.0 * c.b) / 255),
             static_cast<float>(128 + (112.0 * c.r - 93.786 * c.g - 18.214 * c.b) / 255)};
}

// The classic RoboCup colours.
constexpr Rgb kFloor{150, 140, 128};       // hall floor beyond the carpet
constexpr Rgb kCarpet{30, 130, 45};        // green carpet
constexpr Rgb kLine{235, 235, 235};        // white lines
constexpr Rgb kBackground{115, 110, 105};  // hall walls
constexpr Rgb kChassis{95, 95, 95};        // our chassis top, seen by the omni camera (grey)
constexpr Rgb kBody{38, 38, 42};           // our robot's dark body and bumper ring (self_body on)
constexpr Rgb kBumper{28, 28, 30};         // the front bumper
constexpr Rgb kSupport{62, 62, 66};        // mirror supports (dark metal)
constexpr Rgb kBall{255, 100, 0};          // orange
constexpr Rgb kBlue{20, 60, 190};
constexpr Rgb kYellow{235, 210, 20};
constexpr Rgb kBlack{25, 25, 28};          // robots
constexpr Rgb kWhite{245, 245, 245};       // highlights and logos blend towards it
// Things people leave beyond the carpet: bags, shoes, chairs, a cone.
constexpr Rgb kClutter[kClutterColours] = {{200, 90, 30}, {220, 60, 40}, {210, 160, 120}, {90, 60, 40},
                                           {30, 30, 30},  {40, 80, 160}, {230, 200, 60}, {245, 110, 15}};

// The hall's lights: mostly overhead, a little towards +x (field frame).
constexpr Vec3 kLight{0.24, 0.14, 0.96};

struct Stats {
  int count, x0, y0, x1, y1;
  long long sx, sy;
};

// xorshift64*: a fast deterministic noise source (frame noise is seeded per frame and camera).
struct Noise {
  std::uint64_t s;
  std::uint64_t next() noexcept {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ULL;
  }
};

std::uint64_t mix(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Value noise in [-1, 1] on a unit lattice (smoothstep between hashed corners). The corners are
// hashed once into a table around the origin: the carpet's three noise fields are looked up for
// every floor pixel, and hashing each corner there was 43 % of a frame. Outside the table (more
// than kHalf lattice cells out) a corner is hashed as before: the same value either way.
class LatticeNoise {
 public:
  static constexpr std::int64_t kHalf = 64;

  LatticeNoise() = default;  // empty: every corner hashed
  explicit LatticeNoise(std::uint64_t seed) : seed_(seed), table_(static_cast<std::size_t>(kSide * kSide)) {
    for (std::int64_t b = -kHalf; b < kSide - kHalf; ++b)
      for (std::int64_t a = -kHalf; a < kSide - kHalf; ++a) table_[slot(a, b)] = hashed(a, b);
  }

  double at(double x, double y) const noexcept {
    const double fx = std::floor(x), fy = std::floor(y);
    const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
    double tx = x - fx, ty = y - fy;
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    const double a = corner(ix, iy), b = corner(ix + 1, iy), c = corner(ix, iy + 1), d = corner(ix + 1, iy + 1);
    return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
  }

 private:
  static constexpr std::int64_t kSide = 2 * kHalf + 2;  // corners -kHalf .. kHalf + 1
  static std::size_t slot(std::int64_t a, std::int64_t b) noexcept { return static_cast<std::size_t>((b + kHalf) * kSide + a + kHalf); }
  double hashed(std::int64_t a, std::int64_t b) const noexcept {
    const std::uint64_t h = mix(seed_ ^ mix(static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(b)));
    return static_cast<double>(h >> 11) * (2.0 / 9007199254740992.0) - 1.0;
  }
  double corner(std::int64_t a, std::int64_t b) const noexcept {
    const bool inside = a >= -kHalf && a < kSide - kHalf && b >= -kHalf && b < kSide - kHalf;
    return inside && !table_.empty() ? table_[slot(a, b)] : hashed(a, b);
  }

  std::uint64_t seed_ = 0;
  std::vector<double> table_;
};

double dot(Vec3 a, Vec3 b) noexcept { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 unit(Vec3 a) noexcept {
  const double l = std::sqrt(dot(a, a));
  return {a.x / l, a.y / l, a.z / l};
}

// An object as the renderers see it, field frame.
enum class Shape : std::uint8_t { sphere, cylinder, box };
struct RObject {
  Shape shape;
  double x, y, z, r, h;   // sphere: centre (x, y, z=r), radius; cylinder: base centre, radius, height
  double x0, y0, x1, y1;  // box footprint (z 0..h)
  double bound_r;         // bounding sphere radius around (x, y, bound_z)
  double bound_z;
  bool casts_shadow;      // ball and robots
};

// What a ray sees of a surface point: lighting and the blend towards white.
struct Look {
  int shade = kUnity;
  int spec = 0;  // 0..255
};

// Objects beyond the carpet, painted on a 5 cm raster of the hall floor (built once).
class ClutterMap {
 public:
  ClutterMap(const FieldSpec& f, double level, std::uint64_t seed) {
    const double hl = f.length / 2 + f.margin, hw = f.width / 2 + f.margin;
    x0_ = -hl - 5;
    y0_ = -hw - 5;
    nx_ = static_cast<long>((2 * hl + 10) / kRes);
    ny_ = static_cast<long>((2 * hw + 10) / kRes);
    cells_.assign(static_cast<std::size_t>(nx_ * ny_), 0);
    std::uint64_t s = mix(seed ^ 0xC1A77E5ULL) | 1;
    auto uni = [&s](double a, double b) {
      s = mix(s);
      return a + (b - a) * (static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0));
    };
    const int n = static_cast<int>(std::lround(60 * level));
    for (int k = 0; k < n; ++k) {
      double x, y;
      const double r = uni(0.05, 0.3);
      do {  // on the hall floor, 0.5 to 4 m beyond the carpet (behind the boards around it)
        x = uni(-hl - 4, hl + 4);
        y = uni(-hw - 4, hw + 4);
      } while (std::abs(x) < hl + 0.5 + r && std::abs(y) < hw + 0.5 + r);
      const auto c = static_cast<std::uint8_t>(1 + static_cast<int>(uni(0, kClutterColours - 0.001)));
      for (long j = cell(y - r, y0_, ny_); j <= cell(y + r, y0_, ny_); ++j)
        for (long i = cell(x - r, x0_, nx_); i <= cell(x + r, x0_, nx_); ++i) {
          const double cx = x0_ + (static_cast<double>(i) + 0.5) * kRes, cy = y0_ + (static_cast<double>(j) + 0.5) * kRes;
          if (std::hypot(cx - x, cy - y) <= r) cells_[static_cast<std::size_t>(j * nx_ + i)] = c;
        }
    }
    any_ = n > 0;
  }
  /// [rt-safe] 0 = nothing, else 1 + clutter colour.
  std::uint8_t at(double x, double y) const noexcept {
    if (!any_) return 0;
    const auto i = static_cast<long>((x - x0_) / kRes), j = static_cast<long>((y - y0_) / kRes);
    if (x < x0_ || y < y0_ || i >= nx_ || j >= ny_) return 0;
    return cells_[static_cast<std::size_t>(j * nx_ + i)];
  }

 private:
  static constexpr double kRes = 0.05;
  static long cell(double v, double v0, long n) { return std::clamp(static_cast<long>((v - v0) / kRes), 0L, n - 1); }
  double x0_ = 0, y0_ = 0;
  long nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> cells_;
  bool any_ = false;
};

// What every renderer shares: the world state of this frame.
struct Scene {
  const World& world;
  std::span<const RObject> objects;
  const FieldMap& map;
  const ClutterMap& clutter;
};

// Base: output size, per-pixel channels, effects, colour pass and per-object pixel statistics.
class CameraRenderer {
 public:
  CameraRenderer(GroundModel ground, const SimSpec& sim, CameraId id)
      : ground_(std::move(ground)), w_(ground_.width()), h_(ground_.height()), id_(id), fx_(sim.effects) {
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    label_.assign(n, kLabelBackground);
    shade_.assign(n, kUnity);
    spec_.assign(n, 0);
    hue_.assign(n, 0);
    gain_.assign(n, kUnity);
    seed_ = mix(sim.seed ^ (static_cast<std::uint64_t>(id) << 56));
    carpet_seed_ = mix(sim.seed ^ 0xCA9E7ULL);
    if (fx_.carpet_variation > 0)
      for (std::uint64_t k = 0; k < 3; ++k) carpet_noise_[k] = LatticeNoise(carpet_seed_ + k);
    const double g = fx_.illumination_gradient, vig = fx_.vignetting;
    const double cx = (w_ - 1) / 2.0, cy = (h_ - 1) / 2.0, rmax2 = cx * cx + cy * cy;
    for (int v = 0; v < h_; ++v)
      for (int u = 0; u < w_; ++u) {
        const double lin = 1.0 + g * ((u / double(w_) - 0.5) * 0.8 + (v / double(h_) - 0.5) * 0.6);
        const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / rmax2;
        gain_[idx(u, v)] =
            static_cast<std::uint16_t>(std::clamp(std::lround(kUnity * fx_.exposure * lin * (1.0 - vig * r2)), 0L, 4095L));
      }
    yrow_.assign(static_cast<std::size_t>(w_), 0);
    urow_.assign(static_cast<std::size_t>(w_ / 2), 0);
    vrow_.assign(static_cast<std::size_t>(w_ / 2), 0);
    tmp_.assign(static_cast<std::size_t>(w_), 0);
    set_label(kLabelFloor, kFloor);
    set_label(kLabelCarpet, kCarpet);
    set_label(kLabelLine, kLine);
    set_label(kLabelBackground, kBackground);
    set_label(kLabelSelf, fx_.self_body > 0 ? kBody : kChassis);
    set_label(kLabelBumper, kBumper);
    set_label(kLabelSupport, kSupport);
    for (int k = 0; k < kClutterColours; ++k) set_label(kLabelClutter0 + k, kClutter[k]);
    white_ = pal_of(kWhite);
    // Shadow casters cast on the floor around them, displaced away from the light.
    shadow_dx_ = -kLight.x / kLight.z;
    shadow_dy_ = -kLight.y / kLight.z;
  }
  virtual ~CameraRenderer() = default;

  const GroundModel& ground() const noexcept { return ground_; }
  const CameraModel& model() const noexcept { return ground_.camera(); }
  const std::vector<std::uint8_t>& labels() const noexcept { return label_; }
  void set_palette(int object, Rgb c) noexcept { set_label(kLabelObject0 + object, c); }

  std::size_t idx(int u, int v) const noexcept {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(u);
  }

  void fill_truth(FrameTruth& t) const noexcept {
    const int c = static_cast<int>(id_);
    for (int o = 0; o < t.object_count; ++o) {
      ObjectTruth& ob = t.objects[static_cast<std::size_t>(o)];
      CameraTruth& ct = ob.camera[static_cast<std::size_t>(c)];
      const Stats& s = stats_[static_cast<std::size_t>(kLabelObject0 + o)];
      ct.pixels = s.count;
      ct.projected_pixels = std::max(s.count, projected_[static_cast<std::size_t>(o)]);
      ct.visible = s.count > 0;
      ct.bbox = s.count > 0 ? PixelBox{s.x0, s.y0, s.x1, s.y1} : PixelBox{};
      ct.centroid = s.count > 0 ? ImagePoint{double(s.sx) / s.count, double(s.sy) / s.count} : ImagePoint{};
      const auto centre = id_ == CameraId::front ? model().point_to_image(Vec3{ob.x_m, ob.y_m, ob.z_m})
                                                 : model().ground_to_image(GroundPoint{ob.x_m, ob.y_m});
      ct.centre_projects = centre.has_value();
      ct.centre = centre.value_or(ImagePoint{});
      const auto contact = model().ground_to_image(GroundPoint{ob.x_m, ob.y_m});
      ct.contact_projects = contact.has_value();
      ct.contact = contact.value_or(ImagePoint{});
    }
    t.rendered_frame[static_cast<std::size_t>(c)] = t.frame;
  }

 protected:
  struct Pal {
    int y, u, v;  // Y - 16, U - 128, V - 128
  };
  // A kTile x kTile square of the image (right and bottom ones clipped): renderers cull per tile.
  struct TileRect {
    int u0, v0, u1, v1;
  };

  Pal pal_of(Rgb c) const noexcept {
    // White balance: the camera's red and blue gains are off by +-s.
    const double s = fx_.white_balance_shift;
    const Yuv q = from_rgb(Rgb{std::min(255.0, c.r * (1 + s)), c.g, std::min(255.0, c.b * (1 - s))});
    return Pal{static_cast<int>(std::lround(q.y - 16)), static_cast<int>(std::lround(q.u - 128)),
               static_cast<int>(std::lround(q.v - 128))};
  }
  void set_label(int label, Rgb c) noexcept { pal_[static_cast<std::size_t>(label)] = pal_of(c); }

  // [init-only] `tiles` becomes the image's tiles, row-major; a renderer's Tile derives from
  // TileRect and fills in its culling bounds afterwards.
  template <class Tile>
  void cut_tiles(std::vector<Tile>& tiles) const {
    const int tw = (w_ + kTile - 1) / kTile, th = (h_ + kTile - 1) / kTile;
    tiles.resize(static_cast<std::size_t>(tw * th));
    for (int ty = 0; ty < th; ++ty)
      for (int tx = 0; tx < tw; ++tx) {
        TileRect& t = tiles[static_cast<std::size_t>(ty * tw + tx)];
        t.u0 = tx * kTile;
        t.v0 = ty * kTile;
        t.u1 = std::min(w_, t.u0 + kTile);
        t.v1 = std::min(h_, t.v0 + kTile);
      }
  }

  // The floor at field point (X, Y) as pixel i sees it: label, carpet tone, clutter.
  void floor_pixel(std::size_t i, double X, double Y, const Scene& sc) noexcept {
    const std::uint8_t cell = sc.map.at(X, Y);
    std::uint8_t lab = cell >= kCellLine0 ? kLabelLine : cell == kCellCarpet ? kLabelCarpet : kLabelFloor;
    if (lab == kLabelFloor) {
      if (const auto c = sc.clutter.at(X, Y)) lab = static_cast<std::uint8_t>(kLabelClutter0 + c - 1);
    } else if (fx_.carpet_variation > 0) {
      carpet_tone(X, Y, lab == kLabelLine, shade_[i], hue_[i]);
    }
    label_[i] = lab;
  }

  // Carpet colour variation (low-frequency brightness and hue), the rolls' nap direction (strips
  // along the field, 2 m wide, alternately lighter) and the seams between them. Lines are painted
  // on the carpet: they share the brightness variation, not the hue.
  void carpet_tone(double X, double Y, bool line, std::uint16_t& shade, std::int8_t& hue) const noexcept {
    const double k = fx_.carpet_variation;
    const double n1 = carpet_noise_[0].at(X / 1.7, Y / 1.7), n2 = carpet_noise_[1].at(X / 0.45, Y / 0.45);
    double f = 1.0 + k * (0.07 * n1 + 0.03 * n2);
    const double strip = (Y + 100.0) / 2.0, frac = strip - std::floor(strip);
    if (!line) {
      f *= (static_cast<long>(std::floor(strip)) % 2) ? 1.0 + 0.04 * k : 1.0 - 0.04 * k;
      if (std::min(frac, 1 - frac) * 2.0 < 0.01) f *= 1.0 - std::min(0.5, 0.15 * k);  // seam: 1 cm
      hue = static_cast<std::int8_t>(std::clamp(std::lround(k * 9.0 * carpet_noise_[2].at(X / 2.3, Y / 2.3)), -60L, 60L));
    }
    shade = static_cast<std::uint16_t>(std::clamp(std::lround(shade * f), 0L, 4095L));
  }

  // Soft shadows of the casters on floor pixels near them. `floor` gives a pixel's floor point in
  // the robot frame; only floor-like labels are darkened.
  template <class Tiles, class FloorAt>
  void cast_shadows(const Scene& sc, const Tiles& tiles, FloorAt floor) noexcept {
    if (fx_.shadows <= 0) return;
    const RobotPose& rp = sc.world.robot();
    const double c = std::cos(rp.heading_rad), s = std::sin(rp.heading_rad);
    const double strength = std::min(0.85, 0.55 * fx_.shadows);
    for (const RObject& ob : sc.objects) {
      if (!ob.casts_shadow) continue;
      const double h = ob.shape == Shape::sphere ? ob.z : ob.h * 0.5;
      const double wx = ob.x + shadow_dx_ * h * 0.5 - rp.x, wy = ob.y + shadow_dy_ * h * 0.5 - rp.y;
      const double lx = c * wx + s * wy, ly = -s * wx + c * wy;
      const double r_in = ob.shape == Shape::sphere ? ob.r * 0.55 : ob.r * 0.95;
      const double r_out = ob.shape == Shape::sphere ? ob.r * 1.15 : ob.r * 1.3;
      for (const auto& t : tiles) {
        if (!t.floor_any || lx + r_out < t.fx0 || lx - r_out > t.fx1 || ly + r_out < t.fy0 || ly - r_out > t.fy1) continue;
        for (int v = t.v0; v < t.v1; ++v)
          for (int u = t.u0; u < t.u1; ++u) {
            const std::size_t i = idx(u, v);
            const std::uint8_t lab = label_[i];
            if (!(lab <= kLabelLine || (lab >= kLabelClutter0 && lab < kLabelObject0))) continue;
            GroundPos g;
            if (!floor(i, g)) continue;
            const double d = std::hypot(g.x - lx, g.y - ly);
            if (d >= r_out) continue;
            const double a = d <= r_in ? 1.0 : 1.0 - (d - r_in) / (r_out - r_in);
            const double f = 1.0 - strength * a * a * (3 - 2 * a);
            shade_[i] = static_cast<std::uint16_t>(std::lround(shade_[i] * f));
          }
      }
    }
  }

  // The ball's look at surface normal n (field frame) seen along direction `view` (towards the
  // surface): overhead lighting, a highlight, seams and logos turning with the ball.
  Look ball_look(Vec3 n, Vec3 view, const std::array<double, 9>& rot) const noexcept {
    // Overhead lights (direct) plus the hall's ambient light, stronger from above (ceiling, lit
    // walls) than from below (the carpet): a lit top, a mid-tone equator, a dark underside.
    const double s = std::min(fx_.ball_shading, 2.0);
    const double lam = std::max(0.0, dot(n, kLight)), facing = std::max(0.0, -dot(n, view));
    const double lit = 0.45 + 0.30 * n.z + 0.50 * lam + 0.08 * facing;  // 0.15 (bottom) .. 1.3 (top)
    double shade = 1.0 + s * (lit - 1.0);
    double spec = 0;
    if (fx_.specular > 0) {
      const Vec3 hv = unit({kLight.x - view.x, kLight.y - view.y, kLight.z - view.z});
      spec = std::min(1.0, 0.9 * fx_.specular) * std::pow(std::max(0.0, dot(n, hv)), 40.0);
    }
    if (fx_.ball_texture > 0) {
      const double k = fx_.ball_texture;
      // Body frame normal: R^T n.
      const Vec3 b{rot[0] * n.x + rot[3] * n.y + rot[6] * n.z, rot[1] * n.x + rot[4] * n.y + rot[7] * n.z,
                   rot[2] * n.x + rot[5] * n.y + rot[8] * n.z};
      const double seam = std::min({std::abs(b.x), std::abs(b.y), std::abs(b.z)});
      if (seam < 0.035 * k) shade *= 0.5;  // three great-circle seams
      const double cap = std::cos(0.42 * std::sqrt(k));
      const double l1 = (b.x + b.y + b.z) * 0.57735, l2 = (b.x - b.y + b.z) * 0.57735;
      if (l1 > cap || -l1 > cap) spec = std::max(spec, std::min(0.85, 0.8 * k));  // white logos
      if (l2 > cap) shade *= 0.3;                                                    // a black one
    }
    return Look{static_cast<int>(std::lround(std::clamp(shade, 0.05, 3.9) * kUnity)),
                static_cast<int>(std::lround(std::clamp(spec, 0.0, 1.0) * 255))};
  }

  // Colour pass: channels -> YUYV with gain, white balance (in the palette), blur, noise, specks
  // and the output range; per-object statistics. Fixed point: shade * gain = 1 << 20 is unity.
  void colour_pass(std::uint8_t* dst, std::size_t stride, std::uint64_t frame, int blur_px) noexcept {
    for (auto& s : stats_) s = Stats{0, w_, h_, -1, -1, 0, 0};
    Noise noise{mix(seed_ ^ mix(frame)) | 1};
    // Triangular noise: sum of two uniform bytes minus 255 (sigma ~104.5), scaled by k / 1024.
    const RowNoise rn{fx_.noise_sigma > 0, fx_.chroma_specks > 0, fx_.colour_range == ColourRange::full,
                      static_cast<int>(std::lround(fx_.noise_sigma / 104.5 * 1024)),
                      static_cast<std::uint64_t>(fx_.chroma_specks * 16777216.0)};
    constexpr std::int64_t kOne = std::int64_t{1} << 20, kChromaMax = kOne + kOne / 8;
    auto pixel = [&](std::size_t i, int& y, int& cu, int& cv) noexcept {
      const Pal& p = pal_[label_[i]];
      const std::int64_t f = static_cast<std::int64_t>(shade_[i]) * gain_[i];
      y = static_cast<int>((p.y * f) >> 20);
      const std::int64_t cf = std::min(f, kChromaMax);
      cu = static_cast<int>((p.u * cf) >> 20);
      cv = static_cast<int>((p.v * cf) >> 20);
      if (const int h = hue_[i]) {  // rotate the chroma by h / 128 rad
        const int u0 = cu;
        cu -= (cv * h) >> 7;
        cv += (u0 * h) >> 7;
      }
      if (const int s = spec_[i]) {
        y += ((white_.y * gain_[i] / kUnity - y) * s) >> 8;
        cu += ((white_.u - cu) * s) >> 8;
        cv += ((white_.v - cv) * s) >> 8;
      }
    };
    for (int v = 0; v < h_; ++v) {
      for (int u = 0; u < w_; u += 2) {
        int ya, ua, va, yb, ub, vb;
        pixel(idx(u, v), ya, ua, va);
        pixel(idx(u + 1, v), yb, ub, vb);
        yrow_[static_cast<std::size_t>(u)] = 16 + ya;
        yrow_[static_cast<std::size_t>(u + 1)] = 16 + yb;
        urow_[static_cast<std::size_t>(u / 2)] = 128 + ((ua + ub) >> 1);
        vrow_[static_cast<std::size_t>(u / 2)] = 128 + ((va + vb) >> 1);
      }
      count_objects(v);
      if (blur_px > 1) {
        box_blur(yrow_.data(), w_, blur_px);
        box_blur(urow_.data(), w_ / 2, std::max(1, blur_px / 2));
        box_blur(vrow_.data(), w_ / 2, std::max(1, blur_px / 2));
      }
      emit_row(dst + static_cast<std::size_t>(v) * stride, noise, rn);
    }
  }

  // The pixel statistics of the objects on row v (label >= kLabelObject0).
  void count_objects(int v) noexcept {
    const std::uint8_t* lab = &label_[idx(0, v)];
    for (int u = 0; u < w_; ++u) {
      if (lab[u] < kLabelObject0) continue;
      Stats& s = stats_[lab[u]];
      ++s.count;
      s.x0 = std::min(s.x0, u);
      s.x1 = std::max(s.x1, u);
      s.y0 = std::min(s.y0, v);
      s.y1 = std::max(s.y1, v);
      s.sx += u;
      s.sy += v;
    }
  }

  // What the sensor adds to a row: noise, chroma specks, and the output range.
  struct RowNoise {
    bool noisy, specks, full;
    int nk;                    // noise scale, / 1024
    std::uint64_t speck_limit;  // of 2^24
  };

  // One row of YUYV out of the row buffers, with the sensor's noise and specks, in the output range.
  void emit_row(std::uint8_t* out, Noise& noise, const RowNoise& rn) noexcept {
    const bool noisy = rn.noisy, specks = rn.specks, full = rn.full;
    const int nk = rn.nk;
    const std::uint64_t speck_limit = rn.speck_limit;
    for (int u = 0; u < w_; u += 2) {
      int y0 = yrow_[static_cast<std::size_t>(u)], y1 = yrow_[static_cast<std::size_t>(u + 1)];
      int cu = urow_[static_cast<std::size_t>(u / 2)], cv = vrow_[static_cast<std::size_t>(u / 2)];
      if (noisy || specks) {
        const std::uint64_t r = noise.next();
        if (noisy) {
          auto n2 = [nk](std::uint64_t x, int sh2) {
            return ((static_cast<int>((x >> sh2) & 0xff) + static_cast<int>((x >> (sh2 + 8)) & 0xff) - 255) * nk) >> 10;
          };
          y0 += n2(r, 0);
          cu += n2(r, 16) * 3 / 4;
          y1 += n2(r, 32);
          cv += n2(r, 48) * 3 / 4;
        }
        if (specks) {
          // Demosaicing specks: a strong chroma impulse on one pixel pair, any hue.
          const std::uint64_t q = noise.next();
          if ((q & 0xffffff) < speck_limit) {
            const double a = static_cast<double>((q >> 24) & 0xffff) * (2 * kPi / 65536.0);
            const double m = 35.0 + static_cast<double>((q >> 40) & 0x3f);
            cu += static_cast<int>(m * std::cos(a));
            cv += static_cast<int>(m * std::sin(a));
          }
        }
      }
      if (full) {  // studio -> full range
        y0 = ((y0 - 16) * 255 + 109) / 219;
        y1 = ((y1 - 16) * 255 + 109) / 219;
        cu = 128 + ((cu - 128) * 255) / 224;
        cv = 128 + ((cv - 128) * 255) / 224;
      }
      out[2 * u + 0] = to_byte(y0);
      out[2 * u + 1] = to_byte(cu);
      out[2 * u + 2] = to_byte(y1);
      out[2 * u + 3] = to_byte(cv);
    }
  }

  static std::uint8_t to_byte(int x) noexcept { return static_cast<std::uint8_t>(std::clamp(x, 0, 255)); }
  void box_blur(int* row, int n, int len) noexcept {
    const int half = len / 2;
    int acc = 0;
    int cnt = 0;
    // Running sum over [i-half, i+half], clamped at the borders.
    for (int i = 0; i <= std::min(half, n - 1); ++i) acc += row[i], ++cnt;
    for (int i = 0; i < n; ++i) {
      tmp_[static_cast<std::size_t>(i)] = acc / cnt;
      const int add = i + half + 1, sub = i - half;
      if (add < n) acc += row[add], ++cnt;
      if (sub >= 0) acc -= row[sub], --cnt;
    }
    std::memcpy(row, tmp_.data(), static_cast<std::size_t>(n) * sizeof(int));
  }
  // Blur length in pixels for an angular rate (rad/s) at `px_per_rad`, over the exposure.
  int blur_length(double rate, double px_per_rad) const noexcept {
    if (fx_.motion_blur <= 0) return 0;
    return static_cast<int>(std::min(31.0, std::abs(rate) * fx_.exposure_ms * 1e-3 * px_per_rad * fx_.motion_blur));
  }

  GroundModel ground_;
  int w_, h_;
  CameraId id_;
  EffectsSpec fx_;
  std::uint64_t seed_ = 0, carpet_seed_ = 0;
  std::array<LatticeNoise, 3> carpet_noise_;  // brightness (1.7 m, 0.45 m lattices) and hue (2.3 m)
  std::vector<std::uint8_t> label_;
  std::vector<std::uint16_t> shade_;  // kUnity = 1.0
  std::vector<std::uint8_t> spec_;    // blend towards white, 255 = all white
  std::vector<std::int8_t> hue_;      // chroma rotation, 1/128 rad
  std::vector<std::uint16_t> gain_;   // kUnity = 1.0
  std::vector<int> yrow_, urow_, vrow_, tmp_;
  std::array<Pal, kLabels> pal_{};
  Pal white_{};
  std::array<Stats, kLabels> stats_{};
  std::array<int, kMaxObjects> projected_{};  // per object: pixels covered ignoring occlusion
  double shadow_dx_ = 0, shadow_dy_ = 0;
};

// Tile floor box in the robot frame (for the shadow pass).
struct FloorBox {
  bool floor_any = false;
  double fx0 = 0, fy0 = 0, fx1 = 0, fy1 = 0;
};

// ---- front: perspective camera with distortion ------------------------------------------------

class FrontRenderer final : public CameraRenderer {
 public:
  FrontRenderer(GroundModel g, const SimSpec& sim) : CameraRenderer(std::move(g), sim, CameraId::front) {
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    cam_ = ground_.camera_position();
    depth_.assign(n, 0.f);
    // Tiles: mean ray, the largest angle from it to any of the tile's rays, the floor box.
    cut_tiles(tiles_);
    for (Tile& t : tiles_) {
      Vec3 m{};
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          const RayF& r = ground_.ray_node(idx(u, v));
          m.x += r.x, m.y += r.y, m.z += r.z;
        }
      t.d = unit(m);
      double worst = 1.0;
      t.fx0 = t.fy0 = 1e30;
      t.fx1 = t.fy1 = -1e30;
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          const RayF& r = ground_.ray_node(idx(u, v));
          worst = std::min(worst, r.x * t.d.x + r.y * t.d.y + r.z * t.d.z);
          GroundPos gp;
          if (!ground_.floor_node(idx(u, v), gp)) continue;
          t.floor_any = true;
          t.fx0 = std::min(t.fx0, double(gp.x)), t.fx1 = std::max(t.fx1, double(gp.x));
          t.fy0 = std::min(t.fy0, double(gp.y)), t.fy1 = std::max(t.fy1, double(gp.y));
        }
      t.half = std::acos(std::clamp(worst, -1.0, 1.0)) + 1e-3;
    }
    // Our bumper: a dark arc across the bottom of the image (higher in the middle).
    bumper_top_.assign(static_cast<std::size_t>(w_), h_);
    if (fx_.self_body > 0) {
      const double k = std::min(fx_.self_body, 2.0);
      for (int u = 0; u < w_; ++u) {
        const double xn = (u - (w_ - 1) / 2.0) / ((w_ - 1) / 2.0);
        bumper_top_[static_cast<std::size_t>(u)] = static_cast<int>(std::lround(h_ * (1.0 - k * 0.06 * (1.0 - 0.45 * xn * xn))));
      }
    }
  }

  void render(const Scene& sc, std::uint8_t* dst, std::size_t stride) noexcept {
    const RobotPose& rp = sc.world.robot();
    const double c = std::cos(rp.heading_rad), s = std::sin(rp.heading_rad);
    const std::size_t n = label_.size();
    // Floor and background.
    for (std::size_t i = 0; i < n; ++i) {
      shade_[i] = kUnity;
      spec_[i] = 0;
      hue_[i] = 0;
      GroundPos g;
      if (!ground_.floor_node(i, g)) {
        label_[i] = kLabelBackground;
        depth_[i] = std::numeric_limits<float>::infinity();
        continue;
      }
      floor_pixel(i, rp.x + c * g.x - s * g.y, rp.y + s * g.x + c * g.y, sc);
      depth_[i] = static_cast<float>(cam_.z / -ground_.ray_node(i).z);
    }
    cast_shadows(sc, tiles_, [this](std::size_t i, GroundPos& g) { return ground_.floor_node(i, g); });
    // Camera origin in the field frame.
    const double ox = rp.x + c * cam_.x - s * cam_.y, oy = rp.y + s * cam_.x + c * cam_.y, oz = cam_.z;
    projected_.fill(0);
    for (std::size_t o = 0; o < sc.objects.size(); ++o) draw_object(sc, o, ox, oy, oz, c, s);
    for (int u = 0; u < w_; ++u)
      for (int v = bumper_top_[static_cast<std::size_t>(u)]; v < h_; ++v) {
        const std::size_t i = idx(u, v);
        label_[i] = kLabelBumper;
        shade_[i] = static_cast<std::uint16_t>(kUnity * (0.8 + 0.4 * (v - bumper_top_[static_cast<std::size_t>(u)]) / (0.07 * h_)));
        spec_[i] = 0;
        hue_[i] = 0;
      }
    // The exposure: the image moves by yaw_rate * t * fx pixels.
    colour_pass(dst, stride, sc.world.frame(), blur_length(rp.yaw_rate, model().spec().intrinsics.fx));
  }

 private:
  struct Tile : TileRect, FloorBox {
    Vec3 d;
    double half;
  };

  void draw_object(const Scene& sc, std::size_t o, double ox, double oy, double oz, double c, double s) noexcept {
    const RObject& ob = sc.objects[o];
    const auto lab = static_cast<std::uint8_t>(kLabelObject0 + o);
    int& hits = projected_[o];
    // Bounding sphere in the robot frame, relative to the camera.
    const double bx = ob.x - ox, by = ob.y - oy, bz = ob.bound_z - oz;
    const double lx = c * bx + s * by, ly = -s * bx + c * by;
    const double D = std::sqrt(lx * lx + ly * ly + bz * bz);
    const bool inside = D <= ob.bound_r;
    const double ang = inside ? kPi : std::asin(ob.bound_r / D);
    const auto& rot = sc.world.ball_rotation();
    for (const Tile& t : tiles_) {
      if (!inside) {
        const double cosang = (t.d.x * lx + t.d.y * ly + t.d.z * bz) / D;
        if (std::acos(std::clamp(cosang, -1.0, 1.0)) > t.half + ang) continue;
      }
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          const std::size_t i = idx(u, v);
          const RayF& r = ground_.ray_node(i);
          const Vec3 dir{c * r.x - s * r.y, s * r.x + c * r.y, r.z};
          double th;
          Look look;
          if (!intersect(ob, ox, oy, oz, dir, rot, th, look)) continue;
          ++hits;
          if (th >= depth_[i]) continue;
          depth_[i] = static_cast<float>(th);
          label_[i] = lab;
          shade_[i] = static_cast<std::uint16_t>(std::clamp(look.shade, 0, 4095));
          spec_[i] = static_cast<std::uint8_t>(look.spec);
          hue_[i] = 0;
        }
    }
  }

  bool intersect(const RObject& ob, double ox, double oy, double oz, Vec3 d, const std::array<double, 9>& rot, double& t,
                 Look& look) const noexcept {
    const double dx = d.x, dy = d.y, dz = d.z;
    switch (ob.shape) {
      case Shape::sphere: {
        const double px = ox - ob.x, py = oy - ob.y, pz = oz - ob.z;
        const double b = px * dx + py * dy + pz * dz;
        const double cc = px * px + py * py + pz * pz - ob.r * ob.r;
        const double disc = b * b - cc;
        if (disc < 0) return false;
        t = -b - std::sqrt(disc);
        if (t <= 0) return false;
        const Vec3 nrm{(px + t * dx) / ob.r, (py + t * dy) / ob.r, (pz + t * dz) / ob.r};
        look = ball_look(nrm, d, rot);
        return true;
      }
      case Shape::cylinder: {
        const double px = ox - ob.x, py = oy - ob.y;
        const double a = dx * dx + dy * dy;
        double best = std::numeric_limits<double>::infinity();
        double sh = 1.0;
        if (a > 1e-12) {
          const double b = px * dx + py * dy, cc = px * px + py * py - ob.r * ob.r;
          const double disc = b * b - a * cc;
          if (disc >= 0) {
            const double th = (-b - std::sqrt(disc)) / a;
            const double z = oz + th * dz;
            if (th > 0 && z >= 0 && z <= ob.h) {
              best = th;
              const double nx = (px + th * dx) / ob.r, ny = (py + th * dy) / ob.r;
              const double facing = std::max(0.0, -(nx * dx + ny * dy) / std::sqrt(a));
              sh = 0.7 + 0.3 * facing;
            }
          }
        }
        if (oz > ob.h && dz < 0) {  // top cap
          const double th = (ob.h - oz) / dz;
          const double qx = px + th * dx, qy = py + th * dy;
          if (qx * qx + qy * qy <= ob.r * ob.r && th < best) {
            best = th;
            sh = 1.1;
          }
        }
        if (!std::isfinite(best)) return false;
        t = best;
        look = Look{static_cast<int>(sh * kUnity), 0};
        return true;
      }
      case Shape::box: {
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        int axis = -1;
        const double o[3] = {ox, oy, oz}, dd[3] = {dx, dy, dz};
        const double lo[3] = {ob.x0, ob.y0, 0}, hi[3] = {ob.x1, ob.y1, ob.h};
        for (int k = 0; k < 3; ++k) {
          if (std::abs(dd[k]) < 1e-12) {
            if (o[k] < lo[k] || o[k] > hi[k]) return false;
            continue;
          }
          double ta = (lo[k] - o[k]) / dd[k], tb = (hi[k] - o[k]) / dd[k];
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) t0 = ta, axis = k;
          t1 = std::min(t1, tb);
          if (t0 > t1) return false;
        }
        if (axis < 0 || t0 <= 0) return false;
        t = t0;
        look = Look{axis == 0 ? kUnity : axis == 1 ? kUnity * 27 / 32 : kUnity * 35 / 32, 0};
        return true;
      }
    }
    return false;
  }

  Vec3 cam_{};
  std::vector<float> depth_;
  std::vector<int> bumper_top_;  // first bumper row per column (h: none)
  std::vector<Tile> tiles_;
};

// ---- omni: the floor around the robot through the radial map ----------------------------------

class OmniRenderer final : public CameraRenderer {
 public:
  OmniRenderer(GroundModel g, const SimSpec& sim) : CameraRenderer(std::move(g), sim, CameraId::omni) {
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    kind_.resize(n);
    // Our own robot: the chassis top (grey) and, with self_body, its dark body out to the bumper.
    const double k = std::min(fx_.self_body, 2.0);
    self_r_ = sim.robot_radius * (k > 0 ? 0.8 + 0.25 * k : 0.8);
    const double cu = (w_ - 1) / 2.0, cv = (h_ - 1) / 2.0;
    const double support_half = k * 0.009 * h_;  // mirror supports: radial bars, ~4 px wide at 240 rows
    const double support_deg[3] = {60, 180, 300};
    for (int v = 0; v < h_; ++v)
      for (int u = 0; u < w_; ++u) {
        const std::size_t i = idx(u, v);
        GroundPos gp;
        if (!ground_.floor_node(i, gp)) {
          kind_[i] = kOutside;
          continue;
        }
        kind_[i] = std::hypot(gp.x, gp.y) < self_r_ ? kBody : kFloorPx;
        if (k > 0 && kind_[i] == kFloorPx) {
          const double du = u - cu, dv = v - cv;
          for (double a : support_deg) {
            const double ar = a * kPi / 180.0, ex = std::sin(ar), ey = -std::cos(ar);
            const double along = du * ex + dv * ey, across = std::abs(du * ey - dv * ex);
            if (along > 0 && across <= support_half) kind_[i] = kSupportPx;
          }
        }
      }
    cut_tiles(tiles_);
    for (Tile& t : tiles_) {
      t.fx0 = t.fy0 = 1e30;
      t.fx1 = t.fy1 = -1e30;
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          GroundPos gp;
          if (kind_[idx(u, v)] != kFloorPx || !ground_.floor_node(idx(u, v), gp)) continue;
          t.floor_any = true;
          t.fx0 = std::min(t.fx0, double(gp.x)), t.fx1 = std::max(t.fx1, double(gp.x));
          t.fy0 = std::min(t.fy0, double(gp.y)), t.fy1 = std::max(t.fy1, double(gp.y));
        }
    }
  }

  void render(const Scene& sc, std::uint8_t* dst, std::size_t stride, FrameTruth& truth) noexcept {
    const RobotPose& rp = sc.world.robot();
    const double c = std::cos(rp.heading_rad), s = std::sin(rp.heading_rad);
    const std::size_t n = label_.size();
    for (std::size_t i = 0; i < n; ++i) {
      shade_[i] = kUnity;
      spec_[i] = 0;
      hue_[i] = 0;
      GroundPos g;
      if (kind_[i] != kFloorPx || !ground_.floor_node(i, g)) {
        label_[i] = kind_[i] == kBody ? kLabelSelf : kind_[i] == kSupportPx ? kLabelSupport : kLabelBackground;
        continue;
      }
      floor_pixel(i, rp.x + c * g.x - s * g.y, rp.y + s * g.x + c * g.y, sc);
    }
    cast_shadows(sc, tiles_, [this](std::size_t i, GroundPos& g) { return kind_[i] == kFloorPx && ground_.floor_node(i, g); });
    // Footprints, painted goals first and the ball last (it lies on top of everything).
    projected_.fill(0);
    for (std::size_t k = 0; k < sc.objects.size(); ++k) draw_footprint(sc, (k + 1) % sc.objects.size(), c, s);
    // Turning smears the omni image tangentially; approximated as horizontal at mid radius.
    colour_pass(dst, stride, sc.world.frame(), blur_length(rp.yaw_rate, h_ / 4.0));
    line_samples(sc, c, s, truth);
  }

 private:
  enum : std::uint8_t { kOutside, kBody, kFloorPx, kSupportPx };
  struct Tile : TileRect, FloorBox {};

  void draw_footprint(const Scene& sc, std::size_t o, double c, double s) noexcept {
    const RobotPose& rp = sc.world.robot();
    const RObject& ob = sc.objects[o];
    const auto lab = static_cast<std::uint8_t>(kLabelObject0 + o);
    int& hits = projected_[o];
    const double range = model().omni_max_distance();
    const double cxw = ob.shape == Shape::box ? (ob.x0 + ob.x1) / 2 : ob.x;
    const double cyw = ob.shape == Shape::box ? (ob.y0 + ob.y1) / 2 : ob.y;
    const double bx = cxw - rp.x, by = cyw - rp.y;
    const double lx = c * bx + s * by, ly = -s * bx + c * by;
    const double br = ob.shape == Shape::box ? std::hypot(ob.x1 - ob.x0, ob.y1 - ob.y0) / 2 : ob.r;
    if (std::hypot(lx, ly) > range + br) return;
    // Light and view in the robot frame (the camera looks straight down).
    const Vec3 view{0, 0, -1};
    const auto& rot = sc.world.ball_rotation();
    for (const Tile& t : tiles_) {
      if (!t.floor_any || lx + br < t.fx0 || lx - br > t.fx1 || ly + br < t.fy0 || ly - br > t.fy1) continue;
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          const std::size_t i = idx(u, v);
          GroundPos g;
          if (kind_[i] != kFloorPx || !ground_.floor_node(i, g)) continue;
          if (ob.shape == Shape::box) {
            const double X = rp.x + c * g.x - s * g.y, Y = rp.y + s * g.x + c * g.y;
            if (X < ob.x0 || X > ob.x1 || Y < ob.y0 || Y > ob.y1) continue;
            ++hits;
            label_[i] = lab;
            shade_[i] = kUnity;
            continue;
          }
          const double ddx = g.x - lx, ddy = g.y - ly, d2 = ddx * ddx + ddy * ddy;
          if (d2 > ob.r * ob.r) continue;
          ++hits;
          label_[i] = lab;
          spec_[i] = 0;
          hue_[i] = 0;
          if (ob.shape != Shape::sphere) {
            shade_[i] = kUnity;
            continue;
          }
          // Upper hemisphere normal in the robot frame, then in the field frame.
          const double nz = std::sqrt(std::max(0.0, 1 - d2 / (ob.r * ob.r)));
          const double nxr = ddx / ob.r, nyr = ddy / ob.r;
          const Vec3 nf{c * nxr - s * nyr, s * nxr + c * nyr, nz};
          const Look look = ball_look(nf, view, rot);
          shade_[i] = static_cast<std::uint16_t>(std::clamp(look.shade, 0, 4095));
          spec_[i] = static_cast<std::uint8_t>(look.spec);
        }
    }
  }

  // Line samples: those that land on a visible line pixel.
  void line_samples(const Scene& sc, double c, double s, FrameTruth& truth) const noexcept {
    const RobotPose& rp = sc.world.robot();
    const double range = model().omni_max_distance();
    int nl = 0;
    for (const auto& ls : sc.map.samples()) {
      if (nl >= kMaxLineSamples) break;
      const double dx = ls.x - rp.x, dy = ls.y - rp.y;
      if (std::abs(dx) > range || std::abs(dy) > range) continue;
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
      const auto p = model().ground_to_image(GroundPoint{lx, ly});
      if (!p || !model().in_image(*p)) continue;
      const int u = std::clamp(static_cast<int>(std::lround(p->u)), 0, w_ - 1);
      const int v = std::clamp(static_cast<int>(std::lround(p->v)), 0, h_ - 1);
      if (label_[idx(u, v)] != kLabelLine) continue;
      truth.lines[static_cast<std::size_t>(nl++)] = LineSample{ls.type, lx, ly, *p};
    }
    truth.line_sample_count = nl;
  }

  std::vector<std::uint8_t> kind_;
  double self_r_ = 0.2;
  std::vector<Tile> tiles_;
};

std::string resolve(const std::string& p, const std::string& sim_yaml) {
  namespace fs = std::filesystem;
  if (p.empty() || fs::path(p).is_absolute() || fs::exists(p)) return p;
  const fs::path base = fs::path(sim_yaml).parent_path().parent_path() / p;
  if (fs::exists(base)) return base.string();
  return p;
}

}  // namespace

struct Simulator::Impl {
  Impl(const SimSpec& s, const FieldSpec& f, GroundModel front, GroundModel omni)
      : sim(s), field(f), world(s, f), map(f), clutter(f, s.effects.clutter, s.seed), front_r(std::move(front), s),
        omni_r(std::move(omni), s) {
    world.fill_truth(truth);
    objects.resize(static_cast<std::size_t>(truth.object_count));
    set_palettes();
    update_objects();
  }

  void set_palettes() {
    for (int o = 0; o < truth.object_count; ++o) {
      Rgb col = kBlack;
      switch (truth.objects[static_cast<std::size_t>(o)].kind) {
        case ObjectKind::ball: col = kBall; break;
        case ObjectKind::blue_goal:
        case ObjectKind::blue_post: col = kBlue; break;
        case ObjectKind::yellow_goal:
        case ObjectKind::yellow_post: col = kYellow; break;
        case ObjectKind::robot: col = kBlack; break;
      }
      front_r.set_palette(o, col);
      omni_r.set_palette(o, col);
    }
  }

  // Shapes of the truth's objects (same order), field frame.
  void update_objects() noexcept {
    std::size_t k = 0;
    const auto& b = world.ball();
    objects[k++] = RObject{Shape::sphere, b.x, b.y, field.ball_radius, field.ball_radius, 0, 0, 0, 0, 0, field.ball_radius * 1.01,
                           field.ball_radius, true};
    for (bool blue : {true, false}) {
      const Box& g = world.goal(blue);
      const double hx = (g.x1 - g.x0) / 2, hy = (g.y1 - g.y0) / 2, hz = g.z1 / 2;
      objects[k++] = RObject{Shape::box, (g.x0 + g.x1) / 2, (g.y0 + g.y1) / 2, 0, 0, g.z1, g.x0, g.y0, g.x1, g.y1,
                             std::sqrt(hx * hx + hy * hy + hz * hz) * 1.01, hz, false};
    }
    for (const auto& p : world.posts()) {
      const double hh = field.post_height / 2;
      objects[k++] = RObject{Shape::cylinder, p.x, p.y, 0, field.post_radius, field.post_height, 0, 0, 0, 0,
                             std::hypot(field.post_radius, hh) * 1.01, hh, false};
    }
    for (int i = 0; i < world.robot_count(); ++i) {
      const auto& o = world.other(i);
      const double hh = sim.robot_height / 2;
      objects[k++] = RObject{Shape::cylinder, o.x, o.y, 0, sim.robot_radius, sim.robot_height, 0, 0, 0, 0,
                             std::hypot(sim.robot_radius, hh) * 1.01, hh, true};
    }
  }

  Scene scene() const noexcept { return Scene{world, objects, map, clutter}; }

  SimSpec sim;
  FieldSpec field;
  World world;
  FieldMap map;
  ClutterMap clutter;
  FrontRenderer front_r;
  OmniRenderer omni_r;
  FrameTruth truth;
  std::vector<RObject> objects;
};

Simulator::Simulator(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;
Simulator::~Simulator() = default;

Result<Simulator> Simulator::create(const SimSpec& sim, const FieldSpec& field, const CameraModel& front,
                                    const CameraModel& omni, int width, int height) {
  if (auto v = validate(sim); !v) return Unexpected<Error>{v.error()};
  if (auto v = validate(field); !v) return Unexpected<Error>{v.error()};
  if (width < 2 || height < 2 || width > kMaxWidth || height > kMaxHeight || (width % 2) != 0)
    return fail(Errc::invalid_argument, "synthetic camera size " + std::to_string(width) + "x" + std::to_string(height) +
                                            ": width must be even, 2..1280 x 2..960");
  if (front.kind() != geometry::CameraKind::perspective)
    return fail(Errc::invalid_argument, "front camera '" + front.spec().name + "': camera_type must be perspective");
  if (omni.kind() != geometry::CameraKind::omni)
    return fail(Errc::invalid_argument, "omni camera '" + omni.spec().name + "': camera_type must be omni");
  auto f = front.scaled_to(width, height);
  if (!f) return Unexpected<Error>{f.error()};
  auto o = omni.scaled_to(width, height);
  if (!o) return Unexpected<Error>{o.error()};
  auto gf = GroundModel::create(*f);
  if (!gf) return Unexpected<Error>{gf.error()};
  auto go = GroundModel::create(*o);
  if (!go) return Unexpected<Error>{go.error()};
  // The renderers read one node per pixel (kMaxWidth x kMaxHeight stays within a stride-1 model).
  static_assert(static_cast<std::size_t>(kMaxWidth) * kMaxHeight <= GroundModel::kMaxNodes);
  return Simulator(std::make_unique<Impl>(sim, field, std::move(*gf), std::move(*go)));
}

Result<Simulator> Simulator::load(const std::string& sim_yaml, int width, int height) {
  auto s = load_sim(sim_yaml);
  if (!s) return Unexpected<Error>{s.error()};
  return load(*s, sim_yaml, width, height);
}

Result<Simulator> Simulator::load(const SimSpec& spec, const std::string& sim_yaml, int width, int height) {
  auto f = load_field(resolve(spec.field_path, sim_yaml));
  if (!f) return Unexpected<Error>{f.error()};
  auto fr = CameraModel::load(resolve(spec.front_camera_path, sim_yaml));
  if (!fr) return Unexpected<Error>{fr.error()};
  auto om = CameraModel::load(resolve(spec.omni_camera_path, sim_yaml));
  if (!om) return Unexpected<Error>{om.error()};
  return create(spec, *f, *fr, *om, width, height);
}

void Simulator::step(Duration dt) noexcept {
  impl_->world.step(dt);
  impl_->world.fill_truth(impl_->truth);
  impl_->update_objects();
}

RenderError Simulator::render(CameraId cam, std::span<std::uint8_t> dst, std::size_t stride) noexcept {
  const auto row = static_cast<std::size_t>(width()) * 2;
  if (stride == 0) stride = row;
  if (stride < row) return RenderError::bad_stride;
  if (dst.size() < stride * static_cast<std::size_t>(height() - 1) + row) return RenderError::buffer_too_small;
  auto& im = *impl_;
  if (cam == CameraId::front) {
    im.front_r.render(im.scene(), dst.data(), stride);
    im.front_r.fill_truth(im.truth);
  } else {
    im.omni_r.render(im.scene(), dst.data(), stride, im.truth);
    im.omni_r.fill_truth(im.truth);
  }
  return RenderError::ok;
}

const FrameTruth& Simulator::truth() const noexcept { return impl_->truth; }
const CameraModel& Simulator::camera(CameraId cam) const noexcept {
  return cam == CameraId::front ? impl_->front_r.model() : impl_->omni_r.model();
}
const GroundModel& Simulator::ground(CameraId cam) const noexcept {
  return cam == CameraId::front ? impl_->front_r.ground() : impl_->omni_r.ground();
}
std::span<const std::uint8_t> Simulator::labels(CameraId cam) const noexcept {
  const auto& l = cam == CameraId::front ? impl_->front_r.labels() : impl_->omni_r.labels();
  return {l.data(), l.size()};
}
Surface Simulator::surface_of(std::uint8_t label, int* object) noexcept {
  if (object) *object = label >= kLabelObject0 ? label - kLabelObject0 : -1;
  switch (label) {
    case kLabelFloor: return Surface::floor;
    case kLabelCarpet: return Surface::carpet;
    case kLabelLine: return Surface::line;
    case kLabelBackground: return Surface::background;
    case kLabelSelf:
    case kLabelBumper:
    case kLabelSupport: return Surface::own_robot;
    default: return label >= kLabelObject0 ? Surface::object : Surface::clutter;
  }
}
const SimSpec& Simulator::spec() const noexcept { return impl_->sim; }
const FieldSpec& Simulator::field() const noexcept { return impl_->field; }
int Simulator::width() const noexcept { return impl_->front_r.model().width(); }
int Simulator::height() const noexcept { return impl_->front_r.model().height(); }
std::size_t Simulator::frame_bytes() const noexcept {
  return static_cast<std::size_t>(width()) * static_cast<std::size_t>(height()) * 2;
}

}  // namespace reflex::sim
