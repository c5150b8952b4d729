// Top-down raster of the field's floor (1 cm cells: floor, carpet, line of a given type), built
// once from a FieldSpec, and sample points along the centre of every line. The renderers look
// the floor up per pixel here, so a frame costs one memory read per pixel for the floor.
#pragma once

#include <cstdint>
#include <vector>

#include "linux_side/sim/config.hpp"
#include "linux_side/sim/truth.hpp"

namespace reflex::sim {

enum FloorCell : std::uint8_t { kCellFloor = 0, kCellCarpet = 1, kCellLine0 = 2 };  // line: kCellLine0 + LineType

struct WorldLineSample {
  double x, y;
  LineType type;
};

class FieldMap {
 public:
  explicit FieldMap(const FieldSpec& f);
  /// [rt-safe] Cell at field coordinates (metres); floor outside the raster.
  std::uint8_t at(double x, double y) const noexcept {
    const auto ix = static_cast<long>((x - x0_) * inv_res_);
    const auto iy = static_cast<long>((y - y0_) * inv_res_);
    if (x < x0_ || y < y0_ || ix >= nx_ || iy >= ny_) return kCellFloor;
    return cells_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix)];
  }
  const std::vector<WorldLineSample>& samples() const noexcept { return samples_; }

 private:
  void rect(double x0, double x1, double y0, double y1, std::uint8_t v);
  void ring(double cx, double cy, double r_out, double width, std::uint8_t v, int quadrant_x, int quadrant_y);
  void seg_samples(double x0, double y0, double x1, double y1, LineType t);
  void arc_samples(double cx, double cy, double r, double a0, double a1, LineType t);

  double res_ = 0.01, inv_res_ = 100.0;
  double x0_ = 0, y0_ = 0;
  long nx_ = 0, ny_ = 0;
  std::vector<std::uint8_t> cells_;
  std::vector<WorldLineSample> samples_;
};

}  // namespace reflex::sim
