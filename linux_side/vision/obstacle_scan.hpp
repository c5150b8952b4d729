// Obstacle scan (the hard tasks Avoid_Fr / Avoid_Om): a fixed set of radial scan lines inside a
// delimited ring/fan of the image, precomputed at create(). Every activation reads every pixel of
// every line, so its cost does not depend on the scene: exactly pixels_per_scan() pixel reads,
// bounded by rays * (r_max - r_min + 1). Output: the nearest obstacle per angular sector.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct ScanParams {
  std::string kind = "obstacles";
  ColourClass target = ColourClass::obstacle;
  /// Scan centre as fractions of width and height (front: bottom centre, omni: image centre).
  float centre_u = 0.5f, centre_v = 0.5f;
  /// Radii of the delimited region as fractions of the image height.
  float r_min = 0.1f, r_max = 0.5f;
  /// Image angles in degrees, 0 = up (towards row 0), positive clockwise (to the right).
  float angle_from_deg = -180.f, angle_to_deg = 180.f;
  int rays = 64;
  int sectors = 16;  // <= kMaxSectors, rays % sectors == 0
  int min_run = 3;   // consecutive obstacle pixels that make a hit (noise rejection)
};

/// Parameters of "obstacles_front" and "obstacles_omni"; false for another name.
bool scan_params_for(std::string_view kind, ScanParams& out);

class ObstacleScan final : public Tracker {
 public:
  /// [init-only] Precomputes every scan line (and, with geometry, each pixel's ground distance).
  static Result<std::unique_ptr<ObstacleScan>> create(const ScanParams& p, int width, int height, const ColourTable& table,
                                                      const ImageToGround* geometry);
  std::string_view kind() const noexcept override { return params_.kind; }
  TrackError track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept override;
  int width() const noexcept override { return w_; }
  int height() const noexcept override { return h_; }

  /// [rt-safe] The scan alone.
  TrackError scan(const ImageView& frame, const FrameInfo& info, ObstacleScanResult& out, ObjectResult& summary) noexcept;
  /// The constant cost of one scan (pixel reads).
  std::uint32_t pixels_per_scan() const noexcept { return static_cast<std::uint32_t>(pts_.size()); }
  /// The documented bound: rays * (r_max - r_min + 1) in pixels.
  std::uint32_t cost_bound() const noexcept { return bound_; }
  const ScanParams& params() const noexcept { return params_; }

  struct Point {
    std::uint16_t x, y;
    float dist;     // ground distance (m) or image radius (px)
    float bearing;  // ground bearing (rad) or image angle
  };
  /// Ray r's points, near to far (for the debug view).
  const Point* ray_begin(int r) const noexcept { return pts_.data() + ray_start_[static_cast<std::size_t>(r)]; }
  const Point* ray_end(int r) const noexcept { return pts_.data() + ray_start_[static_cast<std::size_t>(r) + 1]; }
  int rays() const noexcept { return params_.rays; }

 private:
  ObstacleScan(const ScanParams& p, int w, int h, const ColourTable& t) : params_(p), w_(w), h_(h), table_(&t) {}
  ScanParams params_;
  int w_, h_;
  const ColourTable* table_;
  bool metric_ = false;
  std::uint32_t bound_ = 0;
  std::vector<Point> pts_;
  std::vector<std::uint32_t> ray_start_;
};

}  // namespace reflex::vision
