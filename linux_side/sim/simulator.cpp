// Rendering. Design note: at construction each camera gets per-pixel tables (front: the unit ray
// of every pixel through the lens distortion, and where it meets the floor; omni: the floor point
// of every pixel from the radial map), plus 16x16-pixel tiles with a bounding cone (front) or
// floor circle (omni). A frame then costs: one floor-raster read per pixel, ray/shape tests only
// in the tiles an object's bounding sphere can touch, and one colour pass that writes YUYV and
// counts every object's visible pixels for the ground truth. All buffers are sized in create().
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
using geometry::GroundPoint;
using geometry::ImagePoint;
using geometry::Vec3;

constexpr double kPi = 3.14159265358979323846;
constexpr int kTile = 16;

// Surface labels of a pixel. Objects follow kLabelObject0 in FrameTruth order.
enum : std::uint8_t { kLabelFloor, kLabelCarpet, kLabelLine, kLabelBackground, kLabelSelf, kLabelObject0 };
constexpr int kLabels = kLabelObject0 + kMaxObjects;

struct Yuv {
  float y, u, v;
};

// BT.601 studio range, what webcams deliver and what OpenCV's YUYV->BGR conversion expects.
constexpr Yuv from_rgb(double r, double g, double b) {
  return Yuv{static_cast<float>(16 + (65.481 * r + 128.553 * g + 24.966 * b) / 255),
             static_cast<float>(128 + (-37.797 * r - 74.203 * g + 112.0 * b) / 255),
             static_cast<float>(128 + (112.0 * r - 93.786 * g - 18.214 * b) / 255)};
}

// The classic RoboCup colours.
constexpr Yuv kFloor = from_rgb(150, 140, 128);      // hall floor beyond the carpet
constexpr Yuv kCarpet = from_rgb(30, 130, 45);       // green carpet
constexpr Yuv kLine = from_rgb(235, 235, 235);       // white lines
constexpr Yuv kBackground = from_rgb(115, 110, 105); // hall walls
constexpr Yuv kSelf = from_rgb(95, 95, 95);          // our own chassis (omni centre)
constexpr Yuv kBall = from_rgb(255, 100, 0);         // orange
constexpr Yuv kBlue = from_rgb(20, 60, 190);
constexpr Yuv kYellow = from_rgb(235, 210, 20);
constexpr Yuv kBlack = from_rgb(25, 25, 28);          // robots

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

// An object as the renderers see it, field frame.
enum class Shape : std::uint8_t { sphere, cylinder, box };
struct RObject {
  Shape shape;
  double x, y, z, r, h;  // sphere: centre (x, y, z=r), radius; cylinder: base centre, radius, height
  double x0, y0, x1, y1;  // box footprint (z 0..h)
  double bound_r;         // bounding sphere radius around (x, y, bound_z)
  double bound_z;
};

// Base: output size, labels, shading, gains, colour pass and per-object pixel statistics.
class CameraRenderer {
 public:
  CameraRenderer(CameraModel model, const SimSpec& sim, CameraId id)
      : model_(std::move(model)), w_(model_.width()), h_(model_.height()), id_(id), fx_(sim.effects) {
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    label_.assign(n, kLabelBackground);
    shade_.assign(n, 128);
    gain_.assign(n, 1024);
    seed_ = mix(sim.seed ^ (static_cast<std::uint64_t>(id) << 56));
    const double g = fx_.illumination_gradient, vig = fx_.vignetting;
    const double cx = (w_ - 1) / 2.0, cy = (h_ - 1) / 2.0, rmax2 = cx * cx + cy * cy;
    for (int v = 0; v < h_; ++v)
      for (int u = 0; u < w_; ++u) {
        const double lin = 1.0 + g * ((u / double(w_) - 0.5) * 0.8 + (v / double(h_) - 0.5) * 0.6);
        const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / rmax2;
        gain_[idx(u, v)] = static_cast<std::uint16_t>(std::clamp(std::lround(1024 * lin * (1.0 - vig * r2)), 0L, 2047L));
      }
    yrow_.assign(static_cast<std::size_t>(w_), 0);
    urow_.assign(static_cast<std::size_t>(w_ / 2), 0);
    vrow_.assign(static_cast<std::size_t>(w_ / 2), 0);
    tmp_.assign(static_cast<std::size_t>(w_), 0);
    set_label(kLabelFloor, kFloor);
    set_label(kLabelCarpet, kCarpet);
    set_label(kLabelLine, kLine);
    set_label(kLabelBackground, kBackground);
    set_label(kLabelSelf, kSelf);
  }
  virtual ~CameraRenderer() = default;

  const CameraModel& model() const noexcept { return model_; }
  void set_palette(int object, Yuv c) noexcept { set_label(kLabelObject0 + object, c); }
  void set_label(int label, Yuv c) noexcept {
    pal_[static_cast<std::size_t>(label)] = Pal{static_cast<int>(std::lround(c.y - 16)), static_cast<int>(std::lround(c.u - 128)),
                                                 static_cast<int>(std::lround(c.v - 128))};
  }

  std::size_t idx(int u, int v) const noexcept {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(w_) + static_cast<std::size_t>(u);
  }

  // Colour pass: labels + shade + gain -> YUYV with noise and blur; per-object statistics.
  // Fixed point: shade 128 = 1.0, gain 1024 = 1.0, so a factor of 1 << 17 is unity.
  void colour_pass(std::uint8_t* dst, std::size_t stride, std::uint64_t frame, int blur_px) noexcept {
    for (auto& s : stats_) s = Stats{0, w_, h_, -1, -1, 0, 0};
    Noise noise{mix(seed_ ^ mix(frame)) | 1};
    const bool noisy = fx_.noise_sigma > 0;
    // Triangular noise: sum of two uniform bytes minus 255 (sigma ~104.5), scaled by k / 1024.
    const int nk = static_cast<int>(std::lround(fx_.noise_sigma / 104.5 * 1024));
    constexpr int kUnity = 1 << 17, kChromaMax = kUnity + kUnity / 8;
    for (int v = 0; v < h_; ++v) {
      const std::uint8_t* lab = &label_[idx(0, v)];
      const std::uint8_t* sh = &shade_[idx(0, v)];
      const std::uint16_t* gn = &gain_[idx(0, v)];
      for (int u = 0; u < w_; u += 2) {
        const Pal& a = pal_[lab[u]];
        const Pal& b = pal_[lab[u + 1]];
        const int fa = sh[u] * gn[u], fb = sh[u + 1] * gn[u + 1];
        yrow_[static_cast<std::size_t>(u)] = 16 + ((a.y * fa) >> 17);
        yrow_[static_cast<std::size_t>(u + 1)] = 16 + ((b.y * fb) >> 17);
        const int ca = std::min(fa, kChromaMax), cb = std::min(fb, kChromaMax);
        urow_[static_cast<std::size_t>(u / 2)] = 128 + ((a.u * ca + b.u * cb) >> 18);
        vrow_[static_cast<std::size_t>(u / 2)] = 128 + ((a.v * ca + b.v * cb) >> 18);
      }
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
      if (blur_px > 1) {
        box_blur(yrow_.data(), w_, blur_px);
        box_blur(urow_.data(), w_ / 2, std::max(1, blur_px / 2));
        box_blur(vrow_.data(), w_ / 2, std::max(1, blur_px / 2));
      }
      std::uint8_t* out = dst + static_cast<std::size_t>(v) * stride;
      if (noisy) {
        for (int u = 0; u < w_; u += 2) {
          const std::uint64_t r = noise.next();
          auto n2 = [nk](std::uint64_t x, int sh2) {
            return ((static_cast<int>((x >> sh2) & 0xff) + static_cast<int>((x >> (sh2 + 8)) & 0xff) - 255) * nk) >> 10;
          };
          out[2 * u + 0] = to_byte(yrow_[static_cast<std::size_t>(u)] + n2(r, 0));
          out[2 * u + 1] = to_byte(urow_[static_cast<std::size_t>(u / 2)] + n2(r, 16) * 3 / 4);
          out[2 * u + 2] = to_byte(yrow_[static_cast<std::size_t>(u + 1)] + n2(r, 32));
          out[2 * u + 3] = to_byte(vrow_[static_cast<std::size_t>(u / 2)] + n2(r, 48) * 3 / 4);
        }
      } else {
        for (int u = 0; u < w_; u += 2) {
          out[2 * u + 0] = to_byte(yrow_[static_cast<std::size_t>(u)]);
          out[2 * u + 1] = to_byte(urow_[static_cast<std::size_t>(u / 2)]);
          out[2 * u + 2] = to_byte(yrow_[static_cast<std::size_t>(u + 1)]);
          out[2 * u + 3] = to_byte(vrow_[static_cast<std::size_t>(u / 2)]);
        }
      }
    }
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
      const auto centre = id_ == CameraId::front ? model_.point_to_image(Vec3{ob.x_m, ob.y_m, ob.z_m})
                                                 : model_.ground_to_image(GroundPoint{ob.x_m, ob.y_m});
      ct.centre_projects = centre.has_value();
      ct.centre = centre.value_or(ImagePoint{});
      const auto contact = model_.ground_to_image(GroundPoint{ob.x_m, ob.y_m});
      ct.contact_projects = contact.has_value();
      ct.contact = contact.value_or(ImagePoint{});
    }
    t.rendered_frame[static_cast<std::size_t>(c)] = t.frame;
  }

 protected:
  // A kTile x kTile square of the image (right and bottom ones clipped): renderers cull per tile.
  struct TileRect {
    int u0, v0, u1, v1;
  };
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

  CameraModel model_;
  int w_, h_;
  CameraId id_;
  EffectsSpec fx_;
  std::uint64_t seed_ = 0;
  std::vector<std::uint8_t> label_, shade_;
  std::vector<std::uint16_t> gain_;  // 1024 = 1.0
  std::vector<int> yrow_, urow_, vrow_, tmp_;
  struct Pal {
    int y, u, v;  // Y - 16, U - 128, V - 128
  };
  std::array<Pal, kLabels> pal_{};
  std::array<Stats, kLabels> stats_{};
  std::array<int, kMaxObjects> projected_{};  // per object: pixels covered ignoring occlusion
};

std::uint8_t floor_label(std::uint8_t cell) noexcept {
  return cell >= kCellLine0 ? kLabelLine : cell == kCellCarpet ? kLabelCarpet : kLabelFloor;
}

// ---- front: perspective camera with distortion ------------------------------------------------

class FrontRenderer final : public CameraRenderer {
 public:
  FrontRenderer(CameraModel model, const SimSpec& sim) : CameraRenderer(std::move(model), sim, CameraId::front) {
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    std::vector<ImagePoint> px(n);
    for (int v = 0; v < h_; ++v)
      for (int u = 0; u < w_; ++u) px[idx(u, v)] = {double(u), double(v)};
    std::vector<Vec3> rays(n);
    model_.image_to_rays(px, rays);
    cam_ = model_.camera_position();
    rx_.resize(n);
    ry_.resize(n);
    rz_.resize(n);
    gx_.resize(n);
    gy_.resize(n);
    gt_.resize(n);
    depth_.assign(n, 0.f);
    for (std::size_t i = 0; i < n; ++i) {
      rx_[i] = static_cast<float>(rays[i].x);
      ry_[i] = static_cast<float>(rays[i].y);
      rz_[i] = static_cast<float>(rays[i].z);
      if (rays[i].z < -1e-4) {
        const double t = cam_.z / -rays[i].z;
        gt_[i] = static_cast<float>(t);
        gx_[i] = static_cast<float>(cam_.x + t * rays[i].x);
        gy_[i] = static_cast<float>(cam_.y + t * rays[i].y);
      } else {
        gt_[i] = std::numeric_limits<float>::infinity();
      }
    }
    // Tiles: mean ray and the largest angle from it to any of the tile's rays.
    cut_tiles(tiles_);
    for (Tile& t : tiles_) {
      Vec3 m{};
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          const auto& r = rays[idx(u, v)];
          m.x += r.x, m.y += r.y, m.z += r.z;
        }
      const double l = std::sqrt(m.x * m.x + m.y * m.y + m.z * m.z);
      t.d = {m.x / l, m.y / l, m.z / l};
      double worst = 1.0;
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u) {
          const auto& r = rays[idx(u, v)];
          worst = std::min(worst, r.x * t.d.x + r.y * t.d.y + r.z * t.d.z);
        }
      t.half = std::acos(std::clamp(worst, -1.0, 1.0)) + 1e-3;
    }
  }

  void render(const World& w, std::span<const RObject> objs, const FieldMap& map, std::uint8_t* dst, std::size_t stride) noexcept {
    const RobotPose& rp = w.robot();
    const double c = std::cos(rp.heading_rad), s = std::sin(rp.heading_rad);
    const auto fc = static_cast<float>(c), fs = static_cast<float>(s);
    const auto frx = static_cast<float>(rp.x), fry = static_cast<float>(rp.y);
    const std::size_t n = label_.size();
    // Floor and background.
    for (std::size_t i = 0; i < n; ++i) {
      shade_[i] = 128;
      if (std::isinf(gt_[i])) {
        label_[i] = kLabelBackground;
        depth_[i] = std::numeric_limits<float>::infinity();
        continue;
      }
      const float X = frx + fc * gx_[i] - fs * gy_[i];
      const float Y = fry + fs * gx_[i] + fc * gy_[i];
      label_[i] = floor_label(map.at(X, Y));
      depth_[i] = gt_[i];
    }
    // Camera origin in the field frame.
    const double ox = rp.x + c * cam_.x - s * cam_.y, oy = rp.y + s * cam_.x + c * cam_.y, oz = cam_.z;
    projected_.fill(0);
    for (std::size_t o = 0; o < objs.size(); ++o) {
      const RObject& ob = objs[o];
      const auto lab = static_cast<std::uint8_t>(kLabelObject0 + o);
      int& hits = projected_[o];
      // Bounding sphere in the robot frame, relative to the camera.
      const double bx = ob.x - ox, by = ob.y - oy, bz = ob.bound_z - oz;
      const double lx = c * bx + s * by, ly = -s * bx + c * by;
      const double D = std::sqrt(lx * lx + ly * ly + bz * bz);
      const bool inside = D <= ob.bound_r;
      const double ang = inside ? kPi : std::asin(ob.bound_r / D);
      for (const Tile& t : tiles_) {
        if (!inside) {
          const double cosang = (t.d.x * lx + t.d.y * ly + t.d.z * bz) / D;
          if (std::acos(std::clamp(cosang, -1.0, 1.0)) > t.half + ang) continue;
        }
        for (int v = t.v0; v < t.v1; ++v)
          for (int u = t.u0; u < t.u1; ++u) {
            const std::size_t i = idx(u, v);
            const double rxr = rx_[i], ryr = ry_[i];
            const double dx = c * rxr - s * ryr, dy = s * rxr + c * ryr, dz = rz_[i];
            double th;
            std::uint8_t shade;
            if (!intersect(ob, ox, oy, oz, dx, dy, dz, th, shade)) continue;
            ++hits;
            if (th >= depth_[i]) continue;
            depth_[i] = static_cast<float>(th);
            label_[i] = lab;
            shade_[i] = shade;
          }
      }
    }
    int blur = 0;
    if (fx_.motion_blur) {
      // 20 ms exposure: the image moves by yaw_rate * t * fx pixels.
      blur = static_cast<int>(std::min(31.0, std::abs(rp.yaw_rate) * 0.02 * model_.spec().intrinsics.fx));
    }
    colour_pass(dst, stride, w.frame(), blur);
  }

 private:
  struct Tile : TileRect {
    Vec3 d;
    double half;
  };

  static bool intersect(const RObject& ob, double ox, double oy, double oz, double dx, double dy, double dz, double& t,
                        std::uint8_t& shade) noexcept {
    switch (ob.shape) {
      case Shape::sphere: {
        const double px = ox - ob.x, py = oy - ob.y, pz = oz - ob.z;
        const double b = px * dx + py * dy + pz * dz;
        const double cc = px * px + py * py + pz * pz - ob.r * ob.r;
        const double disc = b * b - cc;
        if (disc < 0) return false;
        t = -b - std::sqrt(disc);
        if (t <= 0) return false;
        // Lambert shading, light from above and a little behind the camera.
        const double nx = (px + t * dx) / ob.r, ny = (py + t * dy) / ob.r, nz = (pz + t * dz) / ob.r;
        const double lam = std::max(0.0, 0.3 * nx + 0.2 * ny + 0.93 * nz) * 0.6 + std::max(0.0, -(nx * dx + ny * dy + nz * dz)) * 0.4;
        shade = static_cast<std::uint8_t>(128 * (0.6 + 0.45 * lam));
        return true;
      }
      case Shape::cylinder: {
        const double px = ox - ob.x, py = oy - ob.y;
        const double a = dx * dx + dy * dy;
        double best = std::numeric_limits<double>::infinity();
        std::uint8_t sh = 128;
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
              sh = static_cast<std::uint8_t>(128 * (0.7 + 0.3 * facing));
            }
          }
        }
        if (oz > ob.h && dz < 0) {  // top cap
          const double th = (ob.h - oz) / dz;
          const double qx = px + th * dx, qy = py + th * dy;
          if (qx * qx + qy * qy <= ob.r * ob.r && th < best) {
            best = th;
            sh = 140;
          }
        }
        if (!std::isfinite(best)) return false;
        t = best;
        shade = sh;
        return true;
      }
      case Shape::box: {
        double t0 = 0, t1 = std::numeric_limits<double>::infinity();
        int axis = -1;
        const double o[3] = {ox, oy, oz}, d[3] = {dx, dy, dz};
        const double lo[3] = {ob.x0, ob.y0, 0}, hi[3] = {ob.x1, ob.y1, ob.h};
        for (int k = 0; k < 3; ++k) {
          if (std::abs(d[k]) < 1e-12) {
            if (o[k] < lo[k] || o[k] > hi[k]) return false;
            continue;
          }
          double ta = (lo[k] - o[k]) / d[k], tb = (hi[k] - o[k]) / d[k];
          if (ta > tb) std::swap(ta, tb);
          if (ta > t0) t0 = ta, axis = k;
          t1 = std::min(t1, tb);
          if (t0 > t1) return false;
        }
        if (axis < 0 || t0 <= 0) return false;
        t = t0;
        shade = axis == 0 ? 128 : axis == 1 ? 108 : 140;
        return true;
      }
    }
    return false;
  }

  Vec3 cam_{};
  std::vector<float> rx_, ry_, rz_, gx_, gy_, gt_, depth_;
  std::vector<Tile> tiles_;
};

// ---- omni: the floor around the robot through the radial map ----------------------------------

class OmniRenderer final : public CameraRenderer {
 public:
  OmniRenderer(CameraModel model, const SimSpec& sim) : CameraRenderer(std::move(model), sim, CameraId::omni) {
    const auto n = static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_);
    std::vector<ImagePoint> px(n);
    for (int v = 0; v < h_; ++v)
      for (int u = 0; u < w_; ++u) px[idx(u, v)] = {double(u), double(v)};
    std::vector<std::optional<GroundPoint>> g(n);
    model_.image_to_ground(px, g);
    gx_.resize(n);
    gy_.resize(n);
    kind_.resize(n);
    self_r_ = sim.robot_radius * 0.8;
    for (std::size_t i = 0; i < n; ++i) {
      gx_[i] = g[i] ? static_cast<float>(g[i]->x) : 0.f;
      gy_[i] = g[i] ? static_cast<float>(g[i]->y) : 0.f;
      kind_[i] = !g[i] ? 0 : (std::hypot(g[i]->x, g[i]->y) < self_r_ ? 1 : 2);
    }
    cut_tiles(tiles_);
    for (Tile& t : tiles_) {
      double mx = 0, my = 0;
      int cnt = 0;
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u)
          if (kind_[idx(u, v)] == 2) mx += gx_[idx(u, v)], my += gy_[idx(u, v)], ++cnt;
      t.any = cnt > 0;
      t.cx = cnt ? mx / cnt : 0;
      t.cy = cnt ? my / cnt : 0;
      double r = 0;
      for (int v = t.v0; v < t.v1; ++v)
        for (int u = t.u0; u < t.u1; ++u)
          if (kind_[idx(u, v)] == 2) r = std::max(r, std::hypot(gx_[idx(u, v)] - t.cx, gy_[idx(u, v)] - t.cy));
      t.r = r + 1e-3;
    }
  }

  void render(const World& w, std::span<const RObject> objs, const FieldMap& map, std::uint8_t* dst, std::size_t stride,
              FrameTruth& truth) noexcept {
    const RobotPose& rp = w.robot();
    const double c = std::cos(rp.heading_rad), s = std::sin(rp.heading_rad);
    const auto fc = static_cast<float>(c), fs = static_cast<float>(s);
    const auto frx = static_cast<float>(rp.x), fry = static_cast<float>(rp.y);
    const std::size_t n = label_.size();
    for (std::size_t i = 0; i < n; ++i) {
      shade_[i] = 128;
      if (kind_[i] != 2) {
        label_[i] = kind_[i] == 1 ? kLabelSelf : kLabelBackground;
        continue;
      }
      const float X = frx + fc * gx_[i] - fs * gy_[i];
      const float Y = fry + fs * gx_[i] + fc * gy_[i];
      label_[i] = floor_label(map.at(X, Y));
    }
    // Footprints, painted goals first and the ball last (it lies on top of everything).
    const double range = model_.omni_max_distance();
    projected_.fill(0);
    for (std::size_t k = 0; k < objs.size(); ++k) {
      const std::size_t o = (k + 1) % objs.size();  // ball (index 0) last
      const RObject& ob = objs[o];
      const auto lab = static_cast<std::uint8_t>(kLabelObject0 + o);
      int& hits = projected_[o];
      const double cxw = ob.shape == Shape::box ? (ob.x0 + ob.x1) / 2 : ob.x;
      const double cyw = ob.shape == Shape::box ? (ob.y0 + ob.y1) / 2 : ob.y;
      const double bx = cxw - rp.x, by = cyw - rp.y;
      const double lx = c * bx + s * by, ly = -s * bx + c * by;
      const double br = ob.shape == Shape::box ? std::hypot(ob.x1 - ob.x0, ob.y1 - ob.y0) / 2 : ob.r;
      if (std::hypot(lx, ly) > range + br) continue;
      for (const Tile& t : tiles_) {
        if (!t.any || std::hypot(t.cx - lx, t.cy - ly) > t.r + br) continue;
        for (int v = t.v0; v < t.v1; ++v)
          for (int u = t.u0; u < t.u1; ++u) {
            const std::size_t i = idx(u, v);
            if (kind_[i] != 2) continue;
            const double px = gx_[i], py = gy_[i];
            if (ob.shape == Shape::box) {
              const double X = rp.x + c * px - s * py, Y = rp.y + s * px + c * py;
              if (X < ob.x0 || X > ob.x1 || Y < ob.y0 || Y > ob.y1) continue;
              ++hits;
              label_[i] = lab;
            } else {
              const double ddx = px - lx, ddy = py - ly, d2 = ddx * ddx + ddy * ddy;
              if (d2 > ob.r * ob.r) continue;
              ++hits;
              label_[i] = lab;
              if (ob.shape == Shape::sphere)
                shade_[i] = static_cast<std::uint8_t>(128 * (0.65 + 0.4 * std::sqrt(std::max(0.0, 1 - d2 / (ob.r * ob.r)))));
            }
          }
      }
    }
    int blur = 0;
    if (fx_.motion_blur) {
      // Turning smears the omni image tangentially; approximated as horizontal at mid radius.
      blur = static_cast<int>(std::min(31.0, std::abs(rp.yaw_rate) * 0.02 * (h_ / 4.0)));
    }
    colour_pass(dst, stride, w.frame(), blur);

    // Line samples: those that land on a visible line pixel.
    int nl = 0;
    for (const auto& ls : map.samples()) {
      if (nl >= kMaxLineSamples) break;
      const double dx = ls.x - rp.x, dy = ls.y - rp.y;
      if (std::abs(dx) > range || std::abs(dy) > range) continue;
      const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
      const auto p = model_.ground_to_image(GroundPoint{lx, ly});
      if (!p || !model_.in_image(*p)) continue;
      const int u = std::clamp(static_cast<int>(std::lround(p->u)), 0, w_ - 1);
      const int v = std::clamp(static_cast<int>(std::lround(p->v)), 0, h_ - 1);
      if (label_[idx(u, v)] != kLabelLine) continue;
      truth.lines[static_cast<std::size_t>(nl++)] = LineSample{ls.type, lx, ly, *p};
    }
    truth.line_sample_count = nl;
  }

 private:
  struct Tile : TileRect {
    bool any;
    double cx, cy, r;
  };
  std::vector<float> gx_, gy_;
  std::vector<std::uint8_t> kind_;  // 0 outside the map, 1 own chassis, 2 floor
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
  Impl(const SimSpec& s, const FieldSpec& f, CameraModel front, CameraModel omni)
      : sim(s), field(f), world(s, f), map(f), front_r(std::move(front), s), omni_r(std::move(omni), s) {
    world.fill_truth(truth);
    objects.resize(static_cast<std::size_t>(truth.object_count));
    set_palettes();
    update_objects();
  }

  void set_palettes() {
    for (int o = 0; o < truth.object_count; ++o) {
      Yuv col = kBlack;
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
                           field.ball_radius};
    for (bool blue : {true, false}) {
      const Box& g = world.goal(blue);
      const double hx = (g.x1 - g.x0) / 2, hy = (g.y1 - g.y0) / 2, hz = g.z1 / 2;
      objects[k++] = RObject{Shape::box, (g.x0 + g.x1) / 2, (g.y0 + g.y1) / 2, 0, 0, g.z1, g.x0, g.y0, g.x1, g.y1,
                             std::sqrt(hx * hx + hy * hy + hz * hz) * 1.01, hz};
    }
    for (const auto& p : world.posts()) {
      const double hh = field.post_height / 2;
      objects[k++] = RObject{Shape::cylinder, p.x, p.y, 0, field.post_radius, field.post_height, 0, 0, 0, 0,
                             std::hypot(field.post_radius, hh) * 1.01, hh};
    }
    for (int i = 0; i < world.robot_count(); ++i) {
      const auto& o = world.other(i);
      const double hh = sim.robot_height / 2;
      objects[k++] = RObject{Shape::cylinder, o.x, o.y, 0, sim.robot_radius, sim.robot_height, 0, 0, 0, 0,
                             std::hypot(sim.robot_radius, hh) * 1.01, hh};
    }
  }

  SimSpec sim;
  FieldSpec field;
  World world;
  FieldMap map;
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
  return Simulator(std::make_unique<Impl>(sim, field, std::move(*f), std::move(*o)));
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
    im.front_r.render(im.world, im.objects, im.map, dst.data(), stride);
    im.front_r.fill_truth(im.truth);
  } else {
    im.omni_r.render(im.world, im.objects, im.map, dst.data(), stride, im.truth);
    im.omni_r.fill_truth(im.truth);
  }
  return RenderError::ok;
}

const FrameTruth& Simulator::truth() const noexcept { return impl_->truth; }
const CameraModel& Simulator::camera(CameraId cam) const noexcept {
  return cam == CameraId::front ? impl_->front_r.model() : impl_->omni_r.model();
}
const SimSpec& Simulator::spec() const noexcept { return impl_->sim; }
const FieldSpec& Simulator::field() const noexcept { return impl_->field; }
int Simulator::width() const noexcept { return impl_->front_r.model().width(); }
int Simulator::height() const noexcept { return impl_->front_r.model().height(); }
std::size_t Simulator::frame_bytes() const noexcept {
  return static_cast<std::size_t>(width()) * static_cast<std::size_t>(height()) * 2;
}

}  // namespace reflex::sim
