// Colour calibration file (YAML): one YMP region per colour class, read and written by the code.
// Loading validates everything (ranges, unknown classes, overlaps) and names file, line and key in
// its errors; compile() turns a valid config into the ColourTable the trackers use.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct ColourClassConfig {
  ColourClass cls = ColourClass::ball;
  YmpRange range;
  ClassMask may_overlap = 0;  // classes this one may share YMP points with
  int line = 0;               // 1-based line in the source file (0 if built in code)
};

/// The file format (config/colours.yaml):
///   version: 1
///   colour_range: studio            # optional (default studio): the range the samples were in
///   ball_class: ball                # optional (default ball): the class the ball tracker searches;
///                                   # yellow for a yellow FIFA ball (no ball class needed then)
///   allow_overlap: false            # optional; true disables the overlap check altogether
///   classes:
///     ball:  { y: [30, 230], m: [60, 182], p: [110, 160] }
///     line:  { y: [170, 255], m: [0, 25], p: [0, 360], overlaps: [field] }
///     blue:  { y: [20, 200], m: [40, 182], p: [300, 20] }   # p wraps through 0
/// y in [0, 255], m in [0, 182], p in degrees [0, 360]; min <= max for y and m. Two classes that
/// share a YMP point (exactly: a Y and a (U, V) both inside) are an error unless allow_overlap or
/// one lists the other under overlaps.
struct ColourConfig {
  int version = 1;
  ColourRange range = ColourRange::studio;     // of the YUV codes the regions are written in
  ColourClass ball_class = ColourClass::ball;  // what the ball looks like
  bool allow_overlap = false;
  std::vector<ColourClassConfig> classes;
  std::string source = "<memory>";  // file name, for messages

  const ColourClassConfig* find(ColourClass c) const noexcept;
};

/// [non-rt] Parse and validate YAML text; `source` names it in messages.
Result<ColourConfig> parse_colour_config(const std::string& yaml_text, const std::string& source);
/// [non-rt] Read and validate a file.
Result<ColourConfig> load_colour_config(const std::string& path);
/// [non-rt] Validate a config built in code (the checks parse_colour_config makes).
Result<void> validate(const ColourConfig& cfg);
/// [non-rt] YAML text for a config (round-trips through parse_colour_config).
std::string to_yaml(const ColourConfig& cfg);
/// [non-rt] Write to a file (atomically: temp file + rename).
Result<void> save_colour_config(const ColourConfig& cfg, const std::string& path);
/// [init-only] The lookup table of a (validated) config, for frames in `frames` range (the table
/// converts them to the calibration's range; see ColourTable::set_ranges).
ColourTable compile(const ColourConfig& cfg, ColourRange frames = ColourRange::studio);

/// Built-in defaults matched to the synthetic field's palette (the same values as
/// config/colours.yaml), for tests and tools started without a file.
ColourConfig default_colour_config();

}  // namespace reflex::vision
