// Obstacle scan (the hard tasks Avoid_Fr / Avoid_Om): a fixed set of radial scan lines inside a
// delimited ring/fan of the image, precomputed at create() from the camera's config (its
// obstacle_scan section), minus the pixels of the camera's self mask (our own bumper, body, mirror
// supports) and, with geometry, beyond max_distance_m. Every activation reads every pixel of every
// line, so its cost does not depend on the scene: exactly pixels_per_scan() pixel reads, bounded by
// rays * (r_max - r_min + 1). Each point is classified by the mean colour of its pixel pair and its
// width partner's (four Y, two UV samples: half the sensor noise of one pixel). An obstacle point is
// "not free" (not within free_margin of the field, line or ball regions: whatever stands on the
// carpet, any colour, while shadows, carpet variation and noise that move the carpet just outside
// its calibrated box stay free) or, by config, one of a set of classes. Output: the nearest
// obstacle per angular sector.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct ScanParams {
  std::string kind = "obstacles";
  /// Scan centre as fractions of width and height (front: bottom centre, omni: image centre).
  float centre_u = 0.5f, centre_v = 0.5f;
  /// Radii of the delimited region as fractions of the image height.
  float r_min = 0.1f, r_max = 0.5f;
  /// Image angles in degrees, 0 = up (towards row 0), positive clockwise (to the right).
  float angle_from_deg = -180.f, angle_to_deg = 180.f;
  int rays = 64;
  int sectors = 16;  // <= kMaxSectors, rays % sectors == 0
  /// Consecutive obstacle pixels that make a hit (noise rejection), as a fraction of the image
  /// height (0.0125: 3 px at 240 rows, 6 at 480); at least 2 px.
  float min_run = 0.025f;
  /// ...and that wide across the ray: each point is checked with a partner this far to its side
  /// (a fraction of the height; 0 = off), so a thin dark line along a ray (a carpet seam, the
  /// edge of a shadow) is no obstacle while anything that stands on the carpet is.
  float min_width = 0.0125f;
  /// With geometry: obstacles whose foot is up to this distance (m); 0 = the whole ring/fan.
  float max_distance_m = 0;
  /// Pixels this close to the self mask (a fraction of the height) are not scanned either: the
  /// mask's rim blends our body with the carpet.
  float mask_margin = 0.005f;
  /// What is an obstacle: not_free = not one of free_classes (field, line, ball: the ball class of
  /// the colour table); classes = one of obstacle_classes.
  enum class Rule : std::uint8_t { not_free, classes } rule = Rule::not_free;
  ClassMask free_classes = static_cast<ClassMask>(bit(ColourClass::field) | bit(ColourClass::line) | bit(ColourClass::ball));
  ClassMask obstacle_classes = bit(ColourClass::obstacle);
  /// not_free: how far outside a free class's calibrated region a colour still counts as free
  /// (Y levels, M levels, P degrees). A robot (black) is far from the carpet; the carpet in a
  /// soft shadow, under the white-balance shift or sensor noise is just outside its box.
  float free_margin_y = 24.f, free_margin_m = 12.f, free_margin_p_deg = 20.f;
};

/// Parameters of "obstacles_front" and "obstacles_omni"; false for another name.
bool scan_params_for(std::string_view kind, ScanParams& out);

class ObstacleScan final : public Tracker {
 public:
  /// [init-only] Precomputes every scan line (and, with geometry, each pixel's ground distance).
  /// `self_mask` (width * height bytes, non-zero = our own robot; may be empty) removes pixels.
  static Result<std::unique_ptr<ObstacleScan>> create(const ScanParams& p, int width, int height, const ColourTable& table,
                                                      const GroundModel* geometry,
                                                      std::span<const std::uint8_t> self_mask = {});
  std::string_view kind() const noexcept override { return params_.kind; }
  TrackError track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept override;
  int width() const noexcept override { return w_; }
  int height() const noexcept override { return h_; }

  /// [rt-safe] The scan alone.
  TrackError scan(const ImageView& frame, const FrameInfo& info, ObstacleScanResult& out, ObjectResult& summary) noexcept;
  /// The constant cost of one scan (pixel reads: each point and, with min_width, its partner).
  std::uint32_t pixels_per_scan() const noexcept { return reads_; }
  /// The documented bound: rays * (r_max - r_min + 1) pixels, twice with min_width.
  std::uint32_t cost_bound() const noexcept { return bound_; }
  const ScanParams& params() const noexcept { return params_; }

  struct Point {
    std::uint16_t x, y;
    std::uint16_t wx, wy;  // the width partner (== x, y when there is none)
    std::uint8_t gap;     // 1: masked pixels were dropped just before this one (a run restarts)
    std::uint8_t beyond;  // 1: past max_distance_m (a run may go on here, none starts)
    float dist;     // ground distance (m) or image radius (px)
    float bearing;  // ground bearing (rad) or image angle
  };
  /// Ray r's points, near to far (for the debug view).
  const Point* ray_begin(int r) const noexcept { return pts_.data() + ray_start_[static_cast<std::size_t>(r)]; }
  const Point* ray_end(int r) const noexcept { return pts_.data() + ray_start_[static_cast<std::size_t>(r) + 1]; }
  int rays() const noexcept { return params_.rays; }

 private:
  ObstacleScan(const ScanParams& p, int w, int h, const ColourTable& t) : params_(p), w_(w), h_(h), table_(&t) {}
  struct RayGeometry {
    double cx, cy, r0;  // centre and first radius (px)
    int len, width_px, mask_margin;
  };
  void build_ray(int r, const RayGeometry& g, const GroundModel* geo, std::span<const std::uint8_t> mask);
  void build_free_table(const ColourTable& t);
  ScanParams params_;
  int w_, h_;
  const ColourTable* table_;  // classes rule: the camera's table; not_free: free_
  ColourTable free_;          // not_free: the free classes' regions widened by free_margin
  int min_run_px_ = 3;
  std::array<std::uint8_t, 256> obstacle_{};  // per class mask of *table_: 1 = obstacle point
  bool metric_ = false;
  std::uint32_t bound_ = 0, reads_ = 0;
  std::vector<Point> pts_;
  std::vector<std::uint32_t> ray_start_;
};

}  // namespace reflex::vision
