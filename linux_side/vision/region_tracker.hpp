// Region-growing tracker (the paper's section 3): from the object's last position (frame centre if
// unknown) a candidate search walks outwards in square rings over a grid of pixels; a pixel of the
// object's colour seeds an expansion queue that grows the 4-connected region; the region is then
// validated (area, aspect, fill, surrounding colours, touching colours). A refused region stays
// marked visited and the search goes on; the worst case is one pass over the whole grid (plus
// the growth of every refused region, each pixel at most once).
// No allocation per call: the visited map and the queue are sized at create().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

/// Pixel-count parameters (candidate_step, min_area, min_height_px) are given for 320x240 and
/// scale with the frame width (areas with its square), so a tracker behaves the same at 640x480.
struct RegionParams {
  std::string kind = "region";
  ColourClass target = ColourClass::ball;
  /// Candidate grid step (px). Any region containing a step x step square of its colour is hit, so
  /// a ball of diameter d >= step * sqrt(2) is always found; the full scan reads w*h/step^2 pixels.
  int candidate_step = 2;
  std::uint32_t min_area = 6, max_area = 1u << 30;
  float min_aspect = 0, max_aspect = 1e9f;  // bbox height / width
  bool aspect_free_when_cut = false;        // skip the aspect test for regions at the image edge
  float min_fill = 0;                       // area / bbox area
  ClassMask surround = 0;                   // colours expected around the region
  float min_surround = 0;                   // share of the classified surroundings in `surround`
  ClassMask forbid_surround = 0;            // colours that must (nearly) not be around it...
  float max_forbidden = 0;                  // ...at most this share of the surroundings
  int min_height_px = 0;                    // bbox height
  float min_elongation = 0;                 // height / mean row width = height^2 / area
  ClassMask must_surround = 0;              // colours that must be among the surroundings...
  float min_must = 0;                       // ...with at least this share of all of them
  ClassMask touch_below = 0;                // colours expected just below the region (goal on the field)
  float min_touch_below = 0;                // fraction of the region's lower-border neighbours in it
  float min_width_m = 0;                    // with geometry: width of the region's foot on the floor (a goal
                                            // is 2 m wide; a yellow ball of the goal's colour is 0.22 m)
  /// Where the ground position is taken: at the centroid projected to `anchor_height_m` (ball:
  /// its radius), or at the bottom centre of the bounding box on the floor (goal, post).
  enum class Anchor : std::uint8_t { centroid, bottom_centre } anchor = Anchor::centroid;
  float anchor_height_m = 0;
  std::uint32_t forget_after = 20;  // misses after which the last position is dropped
  /// In frames whose sensor noise (estimate_noise) is at least this sigma, classify each pixel
  /// by its 2x2 block's mean colour (half the noise; edges 2 px coarse). 0 = never.
  float blocks_sigma = 0;
  /// From this sigma on, coarse block means of `coarse_w` x `coarse_h` pixels (2 or 4 each): a
  /// goal at sigma 16, whose 2x2 means still scatter out of the calibrated box, in 4x4 blocks (a
  /// quarter of the noise); a thin upright post in 2x4 (its width kept). 0 = never. Block sizes
  /// do not scale with the frame: they average per-pixel sensor noise.
  float coarse_sigma = 0;
  int coarse_w = 4, coarse_h = 4;
  /// A thin object (a post 2-6 px wide) blends with what stands behind it under lens and motion
  /// blur: it keeps its hue but loses chroma. From this share of the class's lower M up to it (and
  /// Y from this share of the way down from the class's lower Y), a pixel of the class's hue counts
  /// as the object too (in frames whose estimated noise is below faint_sigma); it lies on a
  /// class bit the calibration leaves free, in the tracker's own copy of the table. 0 = off.
  float faint_share = 0;
  float faint_sigma = 1e9f;  // ...in frames whose estimated noise is below this sigma
};

/// Parameters of the registry's kinds blue_goal, yellow_goal, blue_post, yellow_post (the ball has
/// its own detector: ball_detector.hpp). False for another name.
bool region_params_for(std::string_view kind, RegionParams& out);

class RegionTracker final : public Tracker {
 public:
  /// [init-only] Sizes the work buffers for width x height frames. `table` and `geometry` (may be
  /// null: no ground positions) are borrowed and must outlive the tracker.
  static Result<std::unique_ptr<RegionTracker>> create(const RegionParams& p, int width, int height,
                                                       const ColourTable& table, const GroundModel* geometry);

  std::string_view kind() const noexcept override { return params_.kind; }
  TrackError track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept override;
  int width() const noexcept override { return w_; }
  int height() const noexcept override { return h_; }
  const RegionParams& params() const noexcept { return params_; }

  /// [rt-safe] The bare search, for callers without a TrackOutput: result and next state.
  TrackError find(const ImageView& frame, const FrameInfo& info, const TrackerState& in, ObjectResult& res,
                  TrackerState& next) noexcept;

 private:
  RegionTracker(const RegionParams& p, int w, int h, const ColourTable& t, const GroundModel* g);
  struct Region;
  bool grow(const ImageView& f, int x0, int y0, Region& r) noexcept;
  // [rt-safe] Class mask of pixel (x, y) of a checked frame (its block's in a noisy frame).
  ClassMask mask_at(const ImageView& f, int x, int y) const noexcept;
  // [rt-safe] Class mask of the coarse block holding (x, y): its mean, computed once per call.
  ClassMask coarse_at(const ImageView& f, int x, int y) const noexcept;
  bool validate(const Region& r, float& confidence) const noexcept;
  // [rt-safe] The classes a region is grown in: the target, and its faint colours in a frame
  // whose noise is below faint_sigma (above it the noise scatters the hall floor into them).
  ClassMask wanted() const noexcept { return faint_ ? want_ : bit(params_.target); }
  // [init-only] Copies the calibration into own_ with the target's faint colours on a free class
  // bit (see RegionParams::faint_share) and searches own_; no-op if off or no bit is free.
  void make_faint_table();
  // [rt-safe] Searches the candidate grid in square rings outwards from the last position (or the
  // centre) for the first valid region; false if there is none.
  bool spiral(const ImageView& f, const TrackerState& in, Region& best, float& conf, std::uint32_t& reads,
              std::uint32_t& rejected) noexcept;
  // [rt-safe] Writes the found region into the result and the tracker state.
  void publish(const Region& best, float conf, ObjectResult& res, TrackerState& next) const noexcept;

  RegionParams params_;
  int w_, h_;
  const ColourTable* table_;
  const GroundModel* geo_;
  ClassMask want_;   // the target's bit, and its faint colours' when on
  ColourTable own_;  // the calibration plus the faint colours (when table_ points here)
  std::vector<std::uint16_t> visited_;  // epoch per pixel: == epoch_ means visited in this call
  std::vector<std::int32_t> queue_;     // expansion queue (pixel indices), capacity w*h
  std::uint16_t epoch_ = 0;
  std::vector<std::uint32_t> noise_pts_;  // where the frame's noise is estimated (y * w + x)
  enum class Blocks : std::uint8_t { pixels, two, coarse } blocks_ = Blocks::pixels;  // this call's
  bool faint_ = true;  // this call grows through the faint colours (noise below faint_sigma)
  int coarse_cols_ = 0;                   // coarse blocks per row
  // The coarse blocks' masks of this call (== epoch_): one mean per block, not per pixel read.
  mutable std::vector<std::uint16_t> coarse_epoch_;
  mutable std::vector<ClassMask> coarse_mask_;
};

}  // namespace reflex::vision
