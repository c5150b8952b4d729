// Fitting colour classes from samples: each class's YMP box from robust statistics of its painted
// pixels (trimmed percentiles of Y, M and — on the circle — P, then a margin), overlaps between
// classes found exactly and split where the samples separate in one dimension (else reported and
// declared, so the overlap check stays on for every other pair), and how well the result
// classifies the samples (own class / other classes / none). [non-rt]
#pragma once

#include <array>
#include <string>
#include <vector>

#include "linux_side/capture/colour_range.hpp"
#include "linux_side/vision/colour_config.hpp"
#include "shared/error.hpp"

namespace reflex::vision::calibrate {

struct FitOptions {
  double trim = 0.01;       // share of samples dropped at each end of every dimension (outliers)
  double margin = 0.15;     // box grows by this share of its span on each side...
  double min_margin_y = 6, min_margin_m = 4, min_margin_p = 4;  // ...and at least this (codes, degrees)
  double achromatic_m = 12; // a class whose median M is below this has no hue: P is the full circle
  ColourRange range = ColourRange::studio;  // the calibration's range (samples come in it)
  ColourClass ball_class = ColourClass::ball;
  bool resolve_overlaps = true;
  double max_loss_to_none = 0.01;  // share of a class's samples a box may give up to leave none samples out
};

/// Samples of one class, YUV codes in FitOptions::range. `none`: samples of what must be no class
/// (the hall floor, the audience): boxes are tightened to leave them out.
struct ClassSamples {
  ColourClass cls = ColourClass::field;
  std::vector<capture::Yuv8> yuv;
  bool none = false;
};

struct ClassFit {
  ColourClass cls = ColourClass::field;
  std::size_t samples = 0;
  bool fitted = false;  // false: kept from the base config (no samples)
  bool achromatic = false;
  YmpRange range;
  double none_inside = 0;                          // share of the none samples its box still holds
  double own = 0;                                  // share of its samples classified as itself
  std::array<double, kColourClassCount> other{};  // share classified as each other class
  double none = 0;                                 // share classified as nothing
};

struct OverlapNote {
  ColourClass a = ColourClass::field, b = ColourClass::field;
  bool resolved = false;
  std::string how;  // "split at M = 21" / "declared: 3.1% of ball's samples fall in yellow"
};

struct FitResult {
  ColourConfig config;
  std::vector<ClassFit> classes;
  std::vector<OverlapNote> overlaps;
  std::vector<std::string> warnings;  // few samples, poor coverage, unresolved overlaps
};

/// [non-rt] Fit every class that has samples; classes of `base` without samples are kept.
/// Samples of class `ball` go to options.ball_class when that is another class (a yellow ball
/// calibrates the yellow class). The result always passes validate().
Result<FitResult> fit_colours(const std::vector<ClassSamples>& samples, const FitOptions& options,
                              const ColourConfig* base = nullptr);

/// [non-rt] How `cfg` classifies the samples (fills own / other / none of `fit`).
void measure(const ColourConfig& cfg, const std::vector<ClassSamples>& samples, std::vector<ClassFit>& fit);

/// [non-rt] A table of the fit for people (80 columns).
std::string fit_table(const FitResult& r);

}  // namespace reflex::vision::calibrate
