// Field lines on the omni camera (the paper's Line process) and the keeper's goal line (KGoal).
// Radial scan lines (fixed at create(), constant read cost) find field->line->field transitions;
// each transition's middle is a line point. Points are then grouped into straight lines by a Hough
// vote (fixed accumulator) — on the ground plane when geometry is given, else in the image — and
// classified: straight (on a fitted line) or curved (centre circle, arcs). KGoal picks the straight
// line that has goal colour beyond it. No allocation per call.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct LineParams {
  std::string kind = "lines_omni";
  bool goal_line = false;  // KGoal: report the goal line as the object
  float centre_u = 0.5f, centre_v = 0.5f;
  float r_min = 0.08f, r_max = 0.48f;  // fractions of image height
  int rays = 96;
  int min_width_px = 1, max_width_px = 12;  // line width along a ray
  int min_votes = 8;                        // points a straight line needs (fewer: chords of arcs)
  float tolerance = 0.04f;                  // distance of a point to its line (m, or px/100 without geometry)
  float max_straight_curvature = 0.2f;      // 1/m: a cluster bent more (radius < 5 m) is an arc (metric only)
};

bool line_params_for(std::string_view kind, LineParams& out);

class LineTracker final : public Tracker {
 public:
  static Result<std::unique_ptr<LineTracker>> create(const LineParams& p, int width, int height, const ColourTable& table,
                                                     const GroundModel* geometry);
  std::string_view kind() const noexcept override { return params_.kind; }
  TrackError track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept override;
  int width() const noexcept override { return w_; }
  int height() const noexcept override { return h_; }
  std::uint32_t pixels_per_scan() const noexcept { return static_cast<std::uint32_t>(pts_.size()); }

 private:
  LineTracker(const LineParams& p, int w, int h, const ColourTable& t) : params_(p), w_(w), h_(h), table_(&t) {}
  struct Point {
    std::uint16_t x, y;
    float gx, gy;  // ground (m) or image/100 coordinates
  };
  // [rt-safe] Appends the line points found along ray r (and whether goal colour lies beyond them).
  void scan_ray(const ImageView& f, int r, LineSet& ls, std::uint32_t& reads) noexcept;
  // [rt-safe] Fills acc_ with the Hough votes of the points not yet on a line.
  void vote(const LineSet& ls, float rbin) noexcept;
  // [rt-safe] Whether the points of line li (direction c, s; offset rho) bend like an arc.
  bool bent(const LineSet& ls, int li, float c, float s, float rho) const noexcept;
  // [rt-safe] Groups the points into straight lines (and marks arcs); returns how many lines.
  int find_lines(LineSet& ls) noexcept;
  // [rt-safe] Frees the arcs' points, calls the leftovers curved if there are many; returns how many are on no line.
  int settle_rest(LineSet& ls) const noexcept;
  // [rt-safe] Picks the goal line (KGoal) among the lines into out.object and out.state.
  void select_kgoal(const LineSet& ls, TrackOutput& out) const noexcept;
  LineParams params_;
  int w_, h_;
  const ColourTable* table_;
  bool metric_ = false;
  std::vector<Point> pts_;
  std::vector<std::uint32_t> ray_start_;
  static constexpr int kAngles = 90, kRhos = 64;
  std::vector<std::uint16_t> acc_;  // kAngles x kRhos votes
  std::vector<float> cos_, sin_;
  float rho_max_ = 1;
  std::array<bool, kMaxLinePoints> goal_beyond_{};
};

}  // namespace reflex::vision
