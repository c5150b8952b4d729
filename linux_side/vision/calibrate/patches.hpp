// Calibration patches: the image areas a person marked (in the calibration window, or in a file
// written by hand or by reflex-sim) as showing one colour class, per frame of a recording. A
// patch is a rectangle, a circle, a polygon or a brush stroke; the file (YAML) names the frame
// size the coordinates are in, so patches made at 320x240 apply to a 640x480 recording. [non-rt]
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision::calibrate {

/// The file format:
///   version: 1
///   size: [320, 240]                  # frame size the coordinates are in
///   patches:
///     - {class: field, frame: 0, rect: [x0, y0, x1, y1]}         # inclusive corners
///     - {class: ball, frame: 3, circle: [cx, cy, r]}
///     - {class: line, frame: 0, polygon: [[x, y], [x, y], [x, y]]}
///     - {class: obstacle, frame: 7, brush: {radius: 4, points: [[x, y], [x, y]]}}
///     - {class: none, frame: 0, rect: [x0, y0, x1, y1]}           # must be no class (hall floor, audience)
/// `frame` counts the frames of the source from 0 (for a recording: its frame index).
/// Rasterised patches: one pixel list per class, and at kNonePatch the "none" patches.
inline constexpr int kNonePatch = kColourClassCount;
using PatchPixels = std::array<std::vector<std::uint32_t>, kColourClassCount + 1>;

struct Patch {
  enum class Shape : std::uint8_t { rect, circle, polygon, brush } shape = Shape::rect;
  ColourClass cls = ColourClass::field;
  bool none = false;  // "class: none": pixels that must not fall in any class (cls is unused)
  int frame = 0;
  std::vector<std::array<double, 2>> points;  // rect: 2 corners; circle: centre; polygon / brush: vertices
  double radius = 0;                          // circle, brush
  int line = 0;                               // in the source file (0: made in code)
};

struct PatchSet {
  int width = 320, height = 240;  // coordinate frame
  std::vector<Patch> patches;
  std::string source = "<memory>";

  /// Highest frame index any patch names (-1 when empty).
  int last_frame() const noexcept;
  /// [non-rt] Pixels (row-major index into a w x h frame) of the patches of `frame`, class by
  /// class: out[c] lists class c's pixels, out[kNonePatch] the none patches'. Coordinates are
  /// scaled from (width, height) to (w, h).
  void rasterise(int frame, int w, int h, PatchPixels& out) const;
};

/// [non-rt] Parse / load (errors name file:line: key), write (atomically).
Result<PatchSet> parse_patches(const std::string& yaml_text, const std::string& source);
Result<PatchSet> load_patches(const std::string& path);
std::string to_yaml(const PatchSet& p);
Result<void> save_patches(const PatchSet& p, const std::string& path);

}  // namespace reflex::vision::calibrate
