// A calibration session: the frames a person looks at, the patches painted on them, the samples
// they give, the fit and the views (frame | classification, per-class histograms). The HighGUI
// window of reflex-calibrate is a thin adapter over on_mouse() / on_key() / canvas(); tests drive
// the same calls without a window. [non-rt]
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "linux_side/capture/colour_range.hpp"
#include "linux_side/vision/calibrate/colour_fit.hpp"
#include "linux_side/vision/calibrate/patches.hpp"
#include "linux_side/vision/image.hpp"

namespace reflex::vision::calibrate {

struct SessionOptions {
  FitOptions fit;                                    // fit.range: the calibration's range
  capture::ColourRange frames = capture::ColourRange::studio;  // what the source delivers
  std::optional<ColourConfig> base;                  // unpainted classes come from it
  std::string patches_out;                           // where key 'w' writes the patches
  std::string colours_out;                           // where key 's' writes the colours
  std::size_t max_frames = 64;                       // frames kept for browsing
};

class CalibrationSession {
 public:
  CalibrationSession(int width, int height, SessionOptions o);

  int width() const noexcept { return w_; }
  int height() const noexcept { return h_; }
  /// [non-rt] Keep a frame (YUYV, the session's size) under its source index; the oldest goes
  /// when more than max_frames are kept (frames with patches stay).
  bool add_frame(const ImageView& frame, int index);
  int frames() const noexcept { return static_cast<int>(frames_.size()); }
  int current_index() const noexcept;
  void select(int k) noexcept;  // k-th kept frame

  /// Samples of every kept frame that has patches, converted to the calibration's range.
  std::vector<ClassSamples> samples() const;
  /// [non-rt] Samples of one frame (e.g. streamed, not kept) under `patches`.
  static void collect(const ImageView& frame, int index, const PatchSet& patches, capture::ColourRange from,
                      capture::ColourRange to, std::vector<ClassSamples>& out);

  /// Painting: the class and brush radius (pixels) new strokes use.
  void set_class(ColourClass c) noexcept { cls_ = c; }
  ColourClass current_class() const noexcept { return cls_; }
  void set_brush(int r) noexcept { brush_ = std::clamp(r, 1, 64); }
  void stroke_begin(double x, double y);
  void stroke_to(double x, double y);
  void stroke_end();
  void undo();
  const PatchSet& patches() const noexcept { return patches_; }
  void set_patches(PatchSet p) { patches_ = std::move(p); }

  /// [non-rt] Fit from the current samples; the result becomes the session's classification.
  Result<const FitResult*> fit();
  const FitResult* last_fit() const noexcept { return fit_ ? &*fit_ : nullptr; }
  /// The colours the views classify with: the last fit, else the base, else nothing.
  const ColourConfig* colours() const noexcept;

  /// [non-rt] Views: the current frame and its classification side by side with the patches
  /// outlined and a status line; the histograms of the samples with the fitted ranges.
  cv::Mat canvas() const;
  cv::Mat histograms() const;
  cv::Mat classified(int k) const;

  /// The window's events (OpenCV's cv::EVENT_* and key codes). Keys: 1..8 class, [ ] brush,
  /// n / p next / previous frame, f fit, u undo, w write patches, s save colours, q / Esc quit.
  /// on_key returns false to quit; `message()` says what the last key did.
  void on_mouse(int event, int x, int y, int flags);
  bool on_key(int key);
  const std::string& message() const noexcept { return message_; }

 private:
  struct Frame {
    int index;
    std::vector<std::uint8_t> yuyv;
    ImageView view() const { return ImageView{yuyv.data(), yuyv.size(), w_, h_, 2 * w_, PixelFormat::yuyv}; }
    int w_, h_;
  };
  bool has_patches(int index) const;
  // Canvas coordinates -> frame pixel (the canvas shows the frame scaled by zoom_).
  bool to_frame(int x, int y, double& fx, double& fy) const;

  int w_, h_;
  SessionOptions o_;
  std::vector<Frame> frames_;
  int cur_ = 0;
  PatchSet patches_;
  ColourClass cls_ = ColourClass::ball;
  int brush_ = 4;
  bool painting_ = false;
  std::optional<FitResult> fit_;
  std::string message_;
  int zoom_ = 1;
};

}  // namespace reflex::vision::calibrate
