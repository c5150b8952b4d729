// Tracker interface: one activation is a pure function (frame, state in) -> (result, state out).
// Trackers own work buffers sized at creation, so track() never allocates, locks or logs and may run
// in a hard or a soft process. One instance is used by one thread at a time (its buffers are scratch).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "linux_side/geometry/ground_model.hpp"
#include "linux_side/vision/image.hpp"
#include "linux_side/vision/result.hpp"
#include "linux_side/vision/ymp.hpp"

namespace reflex::vision {

/// Image <-> ground of a camera: the one model (linux_side/geometry/ground_model.hpp).
using geometry::GroundModel;

/// What a tracker carries from one activation to the next (trivially copyable: it may live in shm).
struct TrackerState {
  bool known = false;          // last position known; else the search starts at the frame centre
  std::uint8_t reserved[3]{};
  float u = 0, v = 0;          // last image position
  std::uint32_t misses = 0;    // consecutive activations without the object
  std::uint64_t last_sequence = 0;
};

/// A field-line point seen by the omni camera, with its classification.
enum class LineKind : std::uint8_t { unclassified, straight, curved };
struct LinePoint {
  float u = 0, v = 0;
  GroundPos ground{};
  std::uint8_t line_id = 0xff;  // index into LineSet::lines, 0xff if none
  LineKind kind = LineKind::unclassified;
  std::uint8_t reserved[2]{};
};
/// A straight field line fitted through line points: ground-plane normal form x cos(a) + y sin(a) = r.
struct FieldLine {
  float angle_rad = 0, distance_m = 0;
  std::uint16_t points = 0;
  std::uint16_t reserved = 0;
};
inline constexpr int kMaxLinePoints = 256;
inline constexpr int kMaxFieldLines = 8;
struct LineSet {
  std::uint16_t n_points = 0, n_lines = 0;
  std::array<LinePoint, kMaxLinePoints> points{};
  std::array<FieldLine, kMaxFieldLines> lines{};
};

/// Nearest obstacle in one angular sector of a scan.
struct ObstacleSector {
  bool found = false;
  std::uint8_t reserved[3]{};
  float angle_from_rad = 0, angle_to_rad = 0;  // image angles around the scan centre
  float u = 0, v = 0;                          // image point of the nearest obstacle pixel
  float distance_m = 0;                        // ground distance (or image radius in px without geometry)
  float bearing_rad = 0;                       // ground bearing (atan2(y, x)); image angle without geometry
};
inline constexpr int kMaxSectors = 32;
struct ObstacleScanResult {
  std::uint16_t n_sectors = 0;
  bool metric = false;  // distances in metres (geometry given) or in pixels
  std::uint8_t reserved = 0;
  std::array<ObstacleSector, kMaxSectors> sectors{};
};

/// Everything one activation produces. Fixed-size; callers preallocate it.
struct TrackOutput {
  ObjectResult object{};     // ball, goal, post, goal line (KGoal: u, v = closest point; ground = foot)
  TrackerState state{};      // the state for the next activation
  LineSet lines{};           // Line, KGoal
  ObstacleScanResult obstacles{};  // Avoid_*
};
static_assert(std::is_trivially_copyable_v<TrackOutput>);

class Tracker {
 public:
  virtual ~Tracker() = default;
  /// The registry name ("ball_front", ...).
  virtual std::string_view kind() const noexcept = 0;
  /// [rt-safe] One activation. The frame is checked (format, size, buffer length) before any pixel
  /// is read; on error `out` holds a not-found result with the frame info and the state unchanged.
  virtual TrackError track(const ImageView& frame, const FrameInfo& info, const TrackerState& in,
                           TrackOutput& out) noexcept = 0;
  /// Frame geometry the tracker was created for.
  virtual int width() const noexcept = 0;
  virtual int height() const noexcept = 0;
};

/// [rt-safe] Map an ImageView::check() outcome to a TrackError.
TrackError check_frame(const ImageView& f, int width, int height) noexcept;
/// [rt-safe] A found object's position on the floor (robot frame) and its distance.
void place_on_ground(ObjectResult& res, const GroundPos& g) noexcept;
/// [rt-safe] The next search starts where this object was found.
void remember_found(const ObjectResult& res, TrackerState& next) noexcept;
/// [rt-safe] The opening of every tracker's find(): an empty result stamped with the frame, the
/// state carried over, then the frame checked against the tracker's size (its error, or ok).
TrackError begin_find(const ImageView& f, int width, int height, const FrameInfo& info, const TrackerState& in,
                      ObjectResult& res, TrackerState& next) noexcept;
/// [rt-safe] Decodes noise sample points (y * width + x, x even) into their pixel pair's bytes:
/// p / width by a multiply — 2^40 / width rounded up is exact for p < 2^24 (4096 x 4096 frames).
class PointDecoder {
 public:
  explicit PointDecoder(int width) noexcept
      : width_(static_cast<std::uint32_t>(width)), inv_w_((std::uint64_t{1} << 40) / static_cast<std::uint64_t>(width) + 1) {}
  const std::uint8_t* pair(const ImageView& f, std::uint32_t p) const noexcept {
    const auto y = static_cast<std::uint32_t>((p * inv_w_) >> 40), x = p - y * width_;
    return f.row(static_cast<int>(y)) + (x >> 1) * 4;
  }

 private:
  std::uint32_t width_;
  std::uint64_t inv_w_;
};
/// [rt-safe] The frame's sensor noise sigma (grey levels), estimated at `points` (pixel-pair
/// positions y * width + x, x even): the median of |Y0 - Y1| of the pairs that classify as
/// carpet, / 0.954 (the median of the difference of two samples of Gaussian noise). 0 if fewer
/// than 16 carpet pairs. One read per point, added to `reads`.
float estimate_noise(const ImageView& f, const ColourTable& table, std::span<const std::uint32_t> points, std::uint32_t& reads) noexcept;
/// [rt-safe] The same with the carpet given as ClassBits(table, ColourClass::field): the same value,
/// from an eighth of the table's cache lines.
float estimate_noise(const ImageView& f, const ClassBits& carpet, std::span<const std::uint32_t> points, std::uint32_t& reads) noexcept;

}  // namespace reflex::vision
