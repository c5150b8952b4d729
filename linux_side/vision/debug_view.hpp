// Debug view: a frame side by side with its colour classification, annotated with the objects
// found (boxes, centres, labels), the obstacle scan lines and hits, and field-line points; written
// as PNG (OpenCV) or shown in a live window when a display exists. [non-rt] throughout.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <span>
#include <string>

#include "linux_side/vision/image.hpp"
#include "linux_side/vision/obstacle_scan.hpp"
#include "linux_side/vision/tracker.hpp"
#include "linux_side/vision/ymp.hpp"
#include "shared/error.hpp"

namespace reflex::vision {

struct DebugObject {
  std::string label;          // "ball", "blue_goal", ...
  ObjectResult result;
};

struct DebugScene {
  std::span<const DebugObject> objects;
  const ObstacleScan* scan = nullptr;          // draws its scan lines
  const ObstacleScanResult* obstacles = nullptr;
  const LineSet* lines = nullptr;
  std::string caption;                         // top-left text ("front #123")
};

/// [non-rt] BGR of a YUYV frame (cv::cvtColor); an error for another format or a bad view.
Result<cv::Mat> to_bgr(const ImageView& frame);
/// [non-rt] One colour per class (first set bit wins); unclassified pixels dark grey.
Result<cv::Mat> classified_bgr(const ImageView& frame, const ColourTable& table);
/// [non-rt] The annotated side-by-side view (2*width x height, scaled up 2x below 400 px width).
Result<cv::Mat> render_debug(const ImageView& frame, const ColourTable& table, const DebugScene& scene);
/// [non-rt] PNG file (cv::imwrite); the error names the path.
Result<void> write_png(const cv::Mat& image, const std::string& path);

/// A live window, only where a display exists ($DISPLAY set and the GUI backend opens it).
class DebugWindow {
 public:
  /// [non-rt] nullopt without a display (then nothing is shown, nothing fails).
  static std::optional<DebugWindow> open_if_display(const std::string& title);
  /// [non-rt] Show an image; returns the key pressed within `wait_ms` (-1 for none).
  int show(const cv::Mat& image, int wait_ms = 1);

 private:
  explicit DebugWindow(std::string t) : title_(std::move(t)) {}
  std::string title_;
};

}  // namespace reflex::vision
