// Self mask: the pixels where a camera sees our own robot (bumper, body, mirror supports), learnt
// from a recording with the field empty: a pixel that is neither field, line nor ball in nearly
// every frame while the robot moves is part of the robot. Pixels that do not see the floor (above
// the horizon, outside the omni map) or lie beyond max_distance_m are never masked: the scans do
// not read them and the ball is searched there. The mask is grown by a margin (lens blur, chroma
// subsampling). [non-rt]
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "linux_side/geometry/ground_model.hpp"
#include "linux_side/vision/image.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision::calibrate {

struct SelfMaskOptions {
  double min_share = 0.9;      // of the frames a pixel is "not free" in to be masked
  double grow = 0.006;         // margin, fraction of the image height (>= 1 px)
  double max_distance_m = 0;   // with geometry: never mask beyond this floor distance (0: no limit)
};

class SelfMaskBuilder {
 public:
  /// `table`, `ground` (may be null) are borrowed.
  SelfMaskBuilder(int width, int height, const ColourTable& table, const geometry::GroundModel* ground, SelfMaskOptions o = {});
  /// [non-rt] Count one frame (YUYV, the builder's size). False for a wrong frame.
  bool add(const ImageView& frame);
  int frames() const noexcept { return frames_; }
  /// [non-rt] The mask (width * height, 1 = own robot) of the frames added so far.
  std::vector<std::uint8_t> mask() const;
  /// Share of the image masked.
  static double coverage(const std::vector<std::uint8_t>& mask);

 private:
  int w_, h_;
  const ColourTable* table_;
  const geometry::GroundModel* ground_;
  SelfMaskOptions o_;
  int frames_ = 0;
  std::vector<std::uint16_t> count_;
  std::vector<std::uint8_t> eligible_;
  ClassMask free_;
};

}  // namespace reflex::vision::calibrate
