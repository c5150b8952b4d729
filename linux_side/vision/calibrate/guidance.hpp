// Camera set-up guidance from calibration samples, in the V4L2 controls reflex already sets
// (cameras.<name>.controls: white_balance, exposure, gain): white lines should be grey (U, V at
// 128 in either range) and bright but not clipped; the carpet not too dark. The advice names the
// control, the direction and, when the current value is known (read back from the camera or
// given), a value to try. [non-rt]
#pragma once

#include <map>
#include <string>
#include <vector>

#include "linux_side/capture/colour_range.hpp"
#include "linux_side/vision/calibrate/colour_fit.hpp"

namespace reflex::vision::calibrate {

struct Advice {
  std::string control;   // "white_balance", "exposure", "gain" (known_v4l2_controls() names)
  std::string why;       // "lines are reddish (V - U = +9)"
  int current = 0;
  bool has_current = false;
  int suggested = 0;     // with has_current
  bool has_suggestion = false;
};

struct Guidance {
  double line_u = 128, line_v = 128, line_y = 0;  // medians of the line samples
  double line_clipped = 0;                         // share of line samples at the range's maximum Y
  double field_y = 0;                              // median Y of the field samples
  bool have_line = false, have_field = false;
  std::vector<Advice> advice;                      // empty: nothing to change
};

/// [non-rt] From the fitted samples (in `range`) and the controls' current values (may be empty).
Guidance guidance(const std::vector<ClassSamples>& samples, capture::ColourRange range,
                  const std::map<std::string, int>& current);
/// [non-rt] For people: the measurements and, per advice, a line; plus a robot.yaml snippet.
std::string guidance_text(const Guidance& g, const std::string& camera);

}  // namespace reflex::vision::calibrate
