// Ball detector (Ball_Fr, Ball_Om): finds every ball-coloured candidate and keeps the best, not the
// first. A sparse grid whose spacing follows the size a ball has at each image position (from the
// ground model) is classified; its ball-coloured runs are joined into components; those of a
// plausible size get a fine look (circle fitted to the lit silhouette, so a shadowed lower half,
// seams, logos and highlights do not move the centre) and a score from size against the expected
// size, roundness, fill, colour consistency and surroundings (a ring outside the ball; shadow below
// it is neutral). Thresholds are ratios to the expected size, so they hold at any resolution.
// Cost: bounded per frame by a hard cap on pixels visited (set at create, reported when hit); no
// allocation after create().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct BallParams {
  std::string kind = "ball";
  float radius_m = 0.11f;  // FIFA size 5
  /// Grid spacing as a fraction of the smallest expected radius along a row (a ball's lit half
  /// then holds at least two samples in each direction; along a row at least a pixel pair).
  float grid_step = 0.7f;
  /// Balls below this radius are not searched for (rows where every ball would be smaller are
  /// skipped): a camera does not resolve them. Pixels, the one sensor-level constant.
  float min_radius_px = 1.5f;
  /// Nor beyond this distance on the floor (metres; 0 = no limit): two thirds of the field's length,
  /// what one robot's camera is asked to cover (teammates see the rest). The same range at every
  /// resolution, so a finer camera does not search the hall floor beyond the far goal for specks.
  float max_distance_m = 12.f;
  /// Without a ground model: the expected radius is unknown; balls between these fractions of
  /// the image height are accepted (the size score is then neutral).
  float free_min_radius = 0.006f, free_max_radius = 0.2f;
  float min_size_ratio = 0.55f, max_size_ratio = 1.9f;  // fitted / expected radius
  float max_roundness = 0.22f;  // RMS distance of the silhouette from the fitted circle / radius
  float min_fill = 0.45f;       // ball-coloured share of the lit (upper) half disc
  float max_inner_field = 0.3f; // field-coloured share inside the disc (a ring is no ball)
  float max_ring_ball = 0.5f;   // ball-coloured share of the ring around it (part of something larger)
  float min_ring_floor = 0.05f; // carpet (or line) share of the ring's upper three quarters: below this
                                // none of it is, so it lies on the hall floor or on a robot (a speck)
  float stand_gap_m = 0.4f;     // a ball lies on the carpet: carpet (or a line, a robot, a goal) within
                                // this floor distance below its foot (past its own shadow, which
                                // reaches about 1.2 radii beyond it; hall-floor clutter stands 0.5 m
                                // or more beyond the carpet's edge)
  float min_aspect = 0.4f;      // height / width of the coloured blob (a lit half is 0.5)
  float min_area_ratio = 0.3f;  // its coloured area / the area a ball has there
  float min_colour_depth = 0.1f;// mean M of its pixels (of their deeper half in a clean frame), as a share of
                                // the ball class's M range above its lower end: below this (+0.2 for the
                                // full score) it is the rim of the colour
  /// A ball far away or smeared by motion blur mixes with the carpet around it: its pixels' chroma
  /// lies between the ball's and the carpet's, at a hue past the ball class's edge (towards yellow
  /// for an orange ball). A fine look grows a blob of ball colour also through the mixes with at
  /// least blend_min_share of the ball's chroma (a region of its own on a class bit the calibration
  /// leaves free), with M from blend_min_m times the ball class's lower end up to the mixes' M
  /// (+15 %); 0 = off. Mixes never start a candidate (the dim edges of a yellow goal have their
  /// hue). They grow the blob in a frame classified pixel by pixel where the expected radius
  /// reaches tiny_radius_px; in a frame classified in 2x2 blocks they count in the disc's fill only
  /// (the blocks blend the rim already; the silhouette would only scatter); a tiny ball in a clean
  /// frame does without them (a chroma speck's chroma smears into mixes around it).
  float blend_min_share = 0.4f;
  float blend_min_m = 0.8f;
  float tiny_radius_px = 3.f;   // below this expected radius a ball's shape says little...
  float tiny_min_score = 0.45f; // ...so its score must be higher
  float min_score = 0.22f;
  int max_candidates = 8;       // fine looks per frame (best pre-scores first)
  /// A candidate scoring this (before the tracking bonus) ends the search: the looks after it are
  /// spent on specks and reflections that almost never beat it (10 of 2846 such looks passed at
  /// all, 2 scored higher, in 2400 frames). 1 or more: every candidate gets its look.
  float enough_score = 0.9f;
  float max_pixels_fraction = 0.25f;  // hard cap on pixels visited per frame, fraction of the frame
  std::uint32_t forget_after = 20;
  /// Noisy frames: when the sensor noise measured on the carpet reaches this sigma (grey levels),
  /// 2x2 blocks are classified instead of single pixels (each read then costs two pixel pairs).
  /// Below it single pixels keep a far ball's shape and a chroma speck one row tall.
  float denoise_sigma = 7.f;
  /// Tracking: within track_reach (fraction of the image height) of where the ball was found in
  /// the last track_frames activations, a candidate needs track_score of the usual score and
  /// passes looser fill / aspect / roundness gates.
  float track_reach = 0.06f;
  std::uint32_t track_frames = 5;
  float track_score = 0.6f;
};

/// Parameters of "ball_front" and "ball_omni"; false for another name.
bool ball_params_for(std::string_view kind, BallParams& out);

/// Bits of ObjectResult::flags set by the detector.
inline constexpr std::uint16_t kBallBudgetHit = 1;   // the pixel cap stopped the search early
inline constexpr std::uint16_t kBallCandidatesCut = 2;  // more plausible candidates than max_candidates

class BallDetector final : public Tracker {
 public:
  /// [init-only] Builds the expected-size table and the search grid for width x height frames.
  /// `table` and `ground` (may be null: sizes unknown, no ground positions) are borrowed and must
  /// outlive the detector; `self_mask` (width * height bytes, non-zero = our own robot, may be
  /// empty) is copied.
  static Result<std::unique_ptr<BallDetector>> create(const BallParams& p, int width, int height, const ColourTable& table,
                                                      const GroundModel* ground, std::span<const std::uint8_t> self_mask = {});

  std::string_view kind() const noexcept override { return params_.kind; }
  TrackError track(const ImageView& frame, const FrameInfo& info, const TrackerState& in, TrackOutput& out) noexcept override;
  int width() const noexcept override { return w_; }
  int height() const noexcept override { return h_; }
  const BallParams& params() const noexcept { return params_; }

  /// [rt-safe] The search alone: result and next state.
  TrackError find(const ImageView& frame, const FrameInfo& info, const TrackerState& in, ObjectResult& res,
                  TrackerState& next) noexcept;
  /// The hard cap on pixels visited per frame, and what the grid alone costs.
  std::uint32_t pixel_budget() const noexcept { return budget_; }
  std::uint32_t grid_pixels() const noexcept { return grid_cost_; }
  /// The sensor noise measured on the last frame (sigma, grey levels) and whether it was searched
  /// in 2x2 blocks.
  float last_noise() const noexcept { return noise_; }
  bool last_denoised() const noexcept { return blocks_; }
  /// [rt-safe] Expected radius (px) of a ball seen at (u, v); 0 where none can be.
  float expected_radius(float u, float v) const noexcept;
  /// [rt-safe] The same from the expected-size table (cells of kCell pixels, interpolated): what the
  /// search uses, without the ground model's ray geometry per call.
  float table_radius(float u, float v) const noexcept;

 private:
  BallDetector(const BallParams& p, int w, int h, const ColourTable& t, const GroundModel* g);
  struct Row {
    int y, step, x0, x1;  // samples at x0, x0 + step, ... <= x1
    bool masked;          // the self mask has pixels on this row
  };
  struct Run {
    int row, x0, x1;
    int parent;
  };
  struct Comp {
    int samples = 0, rows = 0, x0 = 0, x1 = 0, y0 = 0, y1 = 0, last_row = -1;
    float pre = 0;  // pre-score: closeness of the coarse size to the expected one
    bool tiny = false;  // expected radius below tiny_radius_px
  };
  struct Candidate;
  // [init-only] The expected-size table: the ball's radius at each cell centre, 0 beyond the range.
  void fill_expected();
  // [init-only] The grid rows, spaced from the smallest expected radius along each, widened until
  // the grid costs at most 60 % of the pixel budget.
  void lay_rows();
  // [init-only] Fills shade_ from the field (and line) classes of table_.
  void make_shade_table();
  // [init-only] Copies the calibration into own_ with the ball-carpet mixes on a free class bit
  // (see BallParams::blend_min_share) and makes own_ the table searched; no-op if off or no bit is free.
  void make_blend_table();
  // [init-only] Fills mask_x0_ / mask_x1_ from mask_.
  void index_mask();
  // [rt-safe] The height of the ball's centre as the ground model maps it: its radius for a
  // perspective camera, the floor for the omni mirror (whose map is of floor points). ground_ set.
  float centre_height() const noexcept;
  // [rt-safe] Whether a ball centred at (u, v) lies within max_distance_m on the floor (ground_ set).
  bool within_range(float u, float v) const noexcept;
  // [rt-safe] Whether a found ball at (u, v) may be reported: within_range() on a perspective camera.
  bool in_range(float u, float v) const noexcept;
  // [rt-safe] Whether row y has pixels of our own robot between columns x0 and x1.
  bool row_masked(int y, int x0, int x1) const noexcept;
  // [init-only] Fills fine_code_ from want_ and blend_.
  void make_fine_codes();
  // [init-only] Lists in hot_lines_ the colour tables' cache lines that the fine looks may read.
  void find_hot_lines();
  // [rt-safe] Asks for the k-th of `parts` slices of hot_lines_ (one per grid row: the lines come
  // while the grid is scanned, and the fine looks find them in the cache).
  void prefetch_hot_lines(std::size_t k, std::size_t parts) const noexcept;
  // [init-only] The noise estimate's sample points over the searched rows.
  void place_noise_points();
  int find_root(int i) noexcept;
  // [rt-safe] Joins the runs of grid row k (the last ones, up to nruns) to overlapping runs of row kp.
  void join_rows(std::size_t k, std::size_t kp, int nruns) noexcept;
  // [rt-safe] Appends the runs of ball-coloured samples of grid row k (pixel pairs; 2x2 blocks in a
  // noisy frame) from runs_[nruns]; returns the new count. Sets `overflow` if runs_ is full.
  template <bool kBlocks>
  int scan_row(const ImageView& f, std::size_t k, int nruns, bool& overflow) noexcept;
  // [rt-safe] Scans the grid rows into runs of ball colour and joins them into components (comps_
  // at each root run); returns the number of runs. Sets `overflow` if runs_ is full.
  int grid_components(const ImageView& f, std::uint32_t& reads, bool& overflow) noexcept;
  // [rt-safe] Lists in order_ the components of a plausible size, with their pre-scores; returns how many.
  int plausible_components(int nruns, const TrackerState& in, std::uint32_t& rejected) noexcept;
  // [rt-safe] Looks closely at the first k_max of order_ within the pixel budget; false if none is a ball.
  bool fine_looks(const ImageView& f, const TrackerState& in, int k_max, Candidate& best, std::uint32_t& reads,
                  std::uint32_t& rejected, bool& over) noexcept;
  // [rt-safe] Writes the found ball into the result and the tracker state.
  void publish(const Candidate& best, ObjectResult& res, TrackerState& next) const noexcept;
  // [rt-safe] Orders order_[0, n) so that the candidates to look at come first; returns how many.
  int select_candidates(int n) noexcept;
  // [rt-safe] The class of the mean colour of pixels x0..x1 (at most kStripPairs pixel pairs of
  // them) on rows y and y + 1; with `shade`, field also where that mean is shaded carpet (shade_:
  // on whole strips only, the halves' fewer pixels leave noise that reaches its wider bounds).
  ClassMask strip_class(const ImageView& f, int x0, int x1, int y, bool shade, std::uint32_t& reads) const noexcept;
  // [rt-safe] Whether a ball whose foot is at (u, foot_v) lies on the carpet (see the .cpp).
  bool stands_on_floor(const ImageView& f, float u, float foot_v, float rb, ClassMask context, float gap_m,
                       std::uint32_t& reads) const noexcept;
  // [rt-safe] The frame's sensor noise (sigma, grey levels): estimate_noise() at noise_pts_.
  float measure_noise(const ImageView& f, std::uint32_t& reads) const noexcept;
  // [rt-safe] The class of pixel (x, y): in a noisy frame, of its 2x2 block (its pixel pair on rows y
  // and y + 1, luma and chroma averaged first): sensor noise drops by about half, and a ball two
  // pixels across still fills a block.
  ClassMask cls(const ImageView& f, int x, int y) const noexcept { return cls_in(*table_, f, x, y); }
  // [rt-safe] The same in table t (table_ or shade_).
  ClassMask cls_in(const ColourTable& t, const ImageView& f, int x, int y) const noexcept {
    const std::uint8_t* a = f.row(y) + (static_cast<unsigned>(x) >> 1) * 4;
    if (!blocks_) return t.at(f.row(y), x);
    const std::uint8_t* b = f.row(y + 1 < h_ ? y + 1 : y) + (static_cast<unsigned>(x) >> 1) * 4;
    return t.mean_of_pairs(a, b);
  }
  // The fine look at one component; false if it is no ball (or, with `over`, if its window would
  // pass the pixel budget).
  bool analyse(const ImageView& f, const Comp& c, bool tracked, Candidate& out, std::uint32_t& reads, bool& over) noexcept;
  // The steps of analyse(), on one look's state (see the .cpp).
  struct Look;
  // The shares of ball colour, of carpet (upper three quarters) and of a ball's context on the ring around it.
  struct Ring {
    float ball = 0, field = 0, context = 0;
  };
  // [rt-safe] Places the fine window around component c; false if no ball can be there, or (with
  // `over`) if its worst cost would pass the pixel budget.
  bool open_window(const Comp& c, Look& L, std::uint32_t reads, bool& over) const noexcept;
  // [rt-safe] Classifies the window's samples into fine_; returns the ball sample nearest the centre, -1 if none.
  int sample_window(const ImageView& f, const Look& L, std::uint32_t& reads) noexcept;
  // [rt-safe] Whether the blob grows through the ball-carpet mixes (see grow_blob()).
  bool grows_mixes(const Look& L) const noexcept;
  // [rt-safe] Grows the blob of ball samples from `seed` and records its size and extent.
  void grow_blob(Look& L, int seed) noexcept;
  // [rt-safe] Collects the blob's silhouette points, refined at full resolution.
  void silhouette(const ImageView& f, Look& L, std::uint32_t& reads) const noexcept;
  // [rt-safe] Fits a circle to the silhouette (with one outlier-free refit) and tries motion-blur lengths.
  static void fit_ball(Look& L) noexcept;
  // [rt-safe] The shape and size checks; settles the circle and the expected radius at its centre.
  bool shape_ok(Look& L, const BallParams& p) const noexcept;
  // [rt-safe] The ball fill of the disc (the lit half or all of it) and the carpet inside it;
  // records the blob's chroma depths.
  void disc_fill(const ImageView& f, Look& L, float& fill, float& inner) const noexcept;
  // [rt-safe] Samples the ring around the fitted circle.
  void ring_look(const ImageView& f, const Look& L, ClassMask context, Ring& ring, std::uint32_t& reads) const noexcept;
  // [rt-safe] The M of a pixel pair's colour at the ball class's middle brightness (see the .cpp):
  // the colour depth of blobs grown through the mixes (grows_mixes()).
  float lit_modulus(const std::uint8_t* pair) const noexcept;
  // [rt-safe] The colour-depth score (0..1) of the blob's pixels.
  float colour_score(Look& L, float min_colour_depth) const noexcept;

  BallParams params_;
  int w_, h_;
  const ColourTable* table_;
  const GroundModel* ground_;
  ClassMask want_ = 0;
  ClassBits ball_bits_;   // the ball class of table_ as bits: the grid scan's lookups
  ClassBits field_bits_;  // its field class: the noise estimate's
  ClassMask blend_ = 0;  // the ball-carpet mixes' bit in own_ (0: none)
  std::array<std::uint8_t, 256> fine_code_{};  // a sample's fine-window code by its class mask
  // Carpet in shadow or blended with a line: the field class's hue with its lower brightness and
  // chroma bounds relaxed (see make_shade_table()); "field" is its only class.
  ColourTable shade_;
  ColourTable own_;  // the calibration plus the ball-carpet mixes (when table_ points here)
  static constexpr int kCell = 8;  // expected-size table cell (px)
  static constexpr int kRowWords = 4096 / 2 / 64;  // a row's pixel pairs as bits (widest frame)
  int cells_x_ = 0, cells_y_ = 0;
  std::vector<float> expected_;  // per cell: expected radius (px), 0 = no ball there
  std::vector<Row> rows_;
  std::vector<std::uint8_t> mask_;  // self mask (may be empty)
  std::vector<std::int16_t> mask_x0_, mask_x1_;  // per row: its first and last masked column (none: w, -1)
  std::vector<const ClassMask*> hot_lines_;  // see find_hot_lines()
  std::vector<std::uint32_t> noise_pts_;  // pixel-pair sample points for the noise estimate (y * w + x)
  bool blocks_ = false;                   // this frame is classified in 2x2 blocks
  float noise_ = 0;
  std::uint32_t grid_cost_ = 0, budget_ = 0;
  // Scratch (sized at create).
  std::vector<Run> runs_;
  std::vector<int> row_first_;  // first run of each grid row (runs are appended row by row)
  std::vector<Comp> comps_;
  std::vector<int> order_;
  static constexpr int kFine = 56;  // fine window, samples per side at most
  std::vector<std::uint8_t> fine_;  // (64 bytes longer: a row's codes are read 16 at a time)
  // The fine window's rows as bit sets (bit i: sample column i; kFine <= 64): the samples a blob
  // grows through, our own robot's; and the blob's reach, with two empty rows on either side so
  // its 5x5 neighbourhood needs no bounds check (see grow_blob()).
  struct FineRows {
    std::uint64_t grow[kFine], own[kFine];
    std::uint64_t reach[kFine + 4];
  };
  FineRows bits_{};
};

}  // namespace reflex::vision
