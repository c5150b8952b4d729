// Small statistics for the vision tools (calibration, evaluation): offline code, not the hot path.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace reflex::vision {

/// The median of v (the upper one of an even count); 0 if v is empty. Takes a copy to reorder.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace reflex::vision
