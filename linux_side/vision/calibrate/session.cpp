// Calibration session: frames, painting, samples, fit and views (OpenCV drawing).
#include "linux_side/vision/calibrate/session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "linux_side/vision/debug_view.hpp"

namespace reflex::vision::calibrate {
namespace {
// Display colours (BGR) per class, in ColourClass order (as the debug view).
const cv::Scalar kClassBgr[kColourClassCount] = {{0, 128, 255},   {40, 160, 40}, {255, 255, 255}, {200, 60, 20},
                                                 {20, 210, 235},  {90, 90, 90},  {220, 200, 0},   {200, 0, 220}};
}  // namespace

CalibrationSession::CalibrationSession(int width, int height, SessionOptions o) : w_(width), h_(height), o_(std::move(o)) {
  patches_.width = width;
  patches_.height = height;
  zoom_ = width < 400 ? 2 : 1;
}

bool CalibrationSession::add_frame(const ImageView& f, int index) {
  if (f.check(PixelFormat::yuyv, w_, h_) != ImageError::ok) return false;
  Frame fr{index, {}, w_, h_};
  fr.yuyv.resize(static_cast<std::size_t>(w_) * 2 * static_cast<std::size_t>(h_));
  for (int y = 0; y < h_; ++y) std::copy_n(f.row(y), static_cast<std::size_t>(2 * w_), fr.yuyv.begin() + static_cast<long>(y) * 2 * w_);
  frames_.push_back(std::move(fr));
  while (frames_.size() > o_.max_frames) {
    auto it = std::find_if(frames_.begin(), frames_.end(), [this](const Frame& x) { return !has_patches(x.index); });
    if (it == frames_.end()) break;
    frames_.erase(it);
  }
  cur_ = static_cast<int>(frames_.size()) - 1;
  return true;
}

int CalibrationSession::current_index() const noexcept { return frames_.empty() ? -1 : frames_[static_cast<std::size_t>(cur_)].index; }
void CalibrationSession::select(int k) noexcept {
  if (!frames_.empty()) cur_ = std::clamp(k, 0, static_cast<int>(frames_.size()) - 1);
}

bool CalibrationSession::has_patches(int index) const {
  return std::any_of(patches_.patches.begin(), patches_.patches.end(), [index](const Patch& p) { return p.frame == index; });
}

void CalibrationSession::collect(const ImageView& f, int index, const PatchSet& ps, capture::ColourRange from, capture::ColourRange to,
                                 std::vector<ClassSamples>& out) {
  PatchPixels px;
  ps.rasterise(index, f.width, f.height, px);
  for (int c = 0; c <= kNonePatch; ++c) {
    if (px[static_cast<std::size_t>(c)].empty()) continue;
    const bool none = c == kNonePatch;
    const ColourClass cls = none ? ColourClass::field : static_cast<ColourClass>(c);
    auto it = std::find_if(out.begin(), out.end(), [&](const ClassSamples& s) { return s.none == none && (none || s.cls == cls); });
    if (it == out.end()) {
      out.push_back(ClassSamples{cls, {}, none});
      it = out.end() - 1;
    }
    for (const auto i : px[static_cast<std::size_t>(c)]) {
      const int x = static_cast<int>(i % static_cast<std::uint32_t>(f.width)), y = static_cast<int>(i / static_cast<std::uint32_t>(f.width));
      const std::uint8_t* pair = f.row(y) + (x / 2) * 4;
      it->yuv.push_back(capture::convert(capture::Yuv8{pair[(x & 1) * 2], pair[1], pair[3]}, from, to));
    }
  }
}

std::vector<ClassSamples> CalibrationSession::samples() const {
  std::vector<ClassSamples> out;
  for (const auto& f : frames_)
    if (has_patches(f.index)) collect(f.view(), f.index, patches_, o_.frames, o_.fit.range, out);
  return out;
}

void CalibrationSession::stroke_begin(double x, double y) {
  if (frames_.empty()) return;
  Patch p;
  p.shape = Patch::Shape::brush;
  p.cls = cls_;
  p.frame = current_index();
  p.radius = brush_;
  p.points.push_back({x, y});
  patches_.patches.push_back(std::move(p));
  painting_ = true;
}
void CalibrationSession::stroke_to(double x, double y) {
  if (!painting_ || patches_.patches.empty()) return;
  auto& pts = patches_.patches.back().points;
  if (std::hypot(pts.back()[0] - x, pts.back()[1] - y) >= 1.0) pts.push_back({x, y});
}
void CalibrationSession::stroke_end() { painting_ = false; }
void CalibrationSession::undo() {
  if (!patches_.patches.empty()) patches_.patches.pop_back();
}

Result<const FitResult*> CalibrationSession::fit() {
  auto r = fit_colours(samples(), o_.fit, o_.base ? &*o_.base : nullptr);
  if (!r) return Unexpected<Error>{r.error()};
  fit_ = std::move(*r);
  return &*fit_;
}

const ColourConfig* CalibrationSession::colours() const noexcept {
  if (fit_) return &fit_->config;
  if (o_.base) return &*o_.base;
  return nullptr;
}

cv::Mat CalibrationSession::classified(int k) const {
  if (frames_.empty()) return cv::Mat(h_, w_, CV_8UC3, cv::Scalar(40, 40, 40));
  const auto& f = frames_[static_cast<std::size_t>(std::clamp(k, 0, frames() - 1))];
  const ColourConfig* c = colours();
  if (!c) return cv::Mat(h_, w_, CV_8UC3, cv::Scalar(70, 70, 70));
  const ColourTable t = compile(*c, o_.frames);
  auto m = classified_bgr(f.view(), t);
  return m ? *m : cv::Mat(h_, w_, CV_8UC3, cv::Scalar(70, 70, 70));
}

cv::Mat CalibrationSession::canvas() const {
  const int z = zoom_;
  cv::Mat left(h_, w_, CV_8UC3, cv::Scalar(40, 40, 40));
  if (!frames_.empty()) {
    const auto& f = frames_[static_cast<std::size_t>(cur_)];
    left = capture::yuyv_to_bgr(f.yuyv.data(), w_, h_, static_cast<std::size_t>(2 * w_), o_.frames);
  }
  cv::Mat right = classified(cur_);
  cv::Mat a, b;
  cv::resize(left, a, {}, z, z, cv::INTER_NEAREST);
  cv::resize(right, b, {}, z, z, cv::INTER_NEAREST);
  // Patches of this frame, outlined on the frame.
  PatchPixels px;
  patches_.rasterise(current_index(), w_, h_, px);
  for (int c = 0; c < kColourClassCount; ++c) {
    cv::Mat m(h_, w_, CV_8UC1, cv::Scalar(0));
    for (auto i : px[static_cast<std::size_t>(c)]) m.data[i] = 255;
    if (px[static_cast<std::size_t>(c)].empty()) continue;
    cv::resize(m, m, {}, z, z, cv::INTER_NEAREST);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(m, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(a, contours, -1, kClassBgr[c], 1);
  }
  cv::Mat top;
  cv::hconcat(a, b, top);
  cv::Mat bar(24, top.cols, CV_8UC3, cv::Scalar(25, 25, 25));
  char s[200];
  std::snprintf(s, sizeof s, "frame %d (%d/%d)  class %s  brush %d  | 1-8 class  [ ] brush  n/p frame  f fit  u undo  w/s save  q quit",
                current_index(), cur_ + 1, frames(), std::string(to_string(cls_)).c_str(), brush_);
  cv::putText(bar, s, {4, 16}, cv::FONT_HERSHEY_PLAIN, 0.9, kClassBgr[static_cast<int>(cls_)], 1);
  cv::Mat msg(20, top.cols, CV_8UC3, cv::Scalar(25, 25, 25));
  cv::putText(msg, message_, {4, 14}, cv::FONT_HERSHEY_PLAIN, 0.9, cv::Scalar(200, 200, 200), 1);
  cv::Mat out;
  cv::vconcat(std::vector<cv::Mat>{top, bar, msg}, out);
  const cv::Mat h = histograms();
  if (!h.empty()) {
    cv::Mat hh = h;
    if (hh.cols != out.cols) cv::resize(h, hh, cv::Size(out.cols, h.rows * out.cols / h.cols), 0, 0, cv::INTER_AREA);
    cv::vconcat(out, hh, out);
  }
  return out;
}

cv::Mat CalibrationSession::histograms() const {
  const auto smp = samples();
  if (smp.empty()) return {};
  constexpr int kW = 256, kH = 60, kGap = 8;
  const int rows = static_cast<int>(smp.size());
  cv::Mat img(rows * (kH + 14), 3 * (kW + kGap), CV_8UC3, cv::Scalar(20, 20, 20));
  const ColourConfig* cfg = colours();
  for (int r = 0; r < rows; ++r) {
    const auto& s = smp[static_cast<std::size_t>(r)];
    if (s.none) continue;
    const int y0 = r * (kH + 14) + 12;
    cv::putText(img, std::string(to_string(s.cls)) + " (" + std::to_string(s.yuv.size()) + ")", {2, y0 - 2}, cv::FONT_HERSHEY_PLAIN, 0.8,
                kClassBgr[static_cast<int>(s.cls)], 1);
    std::array<std::array<int, kW>, 3> hist{};
    for (const auto& c : s.yuv) {
      const Ymp q = to_ymp(c.y, c.u, c.v);
      ++hist[0][static_cast<std::size_t>(std::clamp(static_cast<int>(q.y), 0, kW - 1))];
      ++hist[1][static_cast<std::size_t>(std::clamp(static_cast<int>(q.m * kW / 182.0), 0, kW - 1))];
      ++hist[2][static_cast<std::size_t>(std::clamp(static_cast<int>(q.p * kW / 360.0), 0, kW - 1))];
    }
    const ColourClassConfig* cc = cfg ? cfg->find(s.cls == ColourClass::ball ? cfg->ball_class : s.cls) : nullptr;
    for (int d = 0; d < 3; ++d) {
      const int x0 = d * (kW + kGap);
      const int peak = std::max(1, *std::max_element(hist[static_cast<std::size_t>(d)].begin(), hist[static_cast<std::size_t>(d)].end()));
      for (int i = 0; i < kW; ++i) {
        const int hgt = hist[static_cast<std::size_t>(d)][static_cast<std::size_t>(i)] * kH / peak;
        if (hgt) cv::line(img, {x0 + i, y0 + kH}, {x0 + i, y0 + kH - hgt}, kClassBgr[static_cast<int>(s.cls)]);
      }
      cv::rectangle(img, {x0, y0}, {x0 + kW - 1, y0 + kH}, cv::Scalar(80, 80, 80));
      if (!cc) continue;
      const double scale = d == 0 ? 1.0 : d == 1 ? kW / 182.0 : kW / 360.0;
      const double lo = d == 0 ? cc->range.y_min : d == 1 ? cc->range.m_min : cc->range.p_from;
      const double hi = d == 0 ? cc->range.y_max : d == 1 ? cc->range.m_max : cc->range.p_to;
      for (double e : {lo, hi}) {
        const int x = x0 + std::clamp(static_cast<int>(e * scale), 0, kW - 1);
        cv::line(img, {x, y0}, {x, y0 + kH}, cv::Scalar(0, 0, 255));
      }
    }
  }
  cv::putText(img, "Y 0..255", {2, img.rows - 2}, cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(150, 150, 150));
  cv::putText(img, "M 0..182", {kW + kGap + 2, img.rows - 2}, cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(150, 150, 150));
  cv::putText(img, "P 0..360 deg", {2 * (kW + kGap) + 2, img.rows - 2}, cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(150, 150, 150));
  return img;
}

bool CalibrationSession::to_frame(int x, int y, double& fx, double& fy) const {
  fx = (x + 0.5) / zoom_ - 0.5;
  fy = (y + 0.5) / zoom_ - 0.5;
  return fx >= 0 && fy >= 0 && fx < w_ && fy < h_;
}

void CalibrationSession::on_mouse(int event, int x, int y, int flags) {
  double fx, fy;
  const bool in = to_frame(x, y, fx, fy);
  if (event == cv::EVENT_LBUTTONDOWN && in) {
    stroke_begin(fx, fy);
  } else if (event == cv::EVENT_MOUSEMOVE && (flags & cv::EVENT_FLAG_LBUTTON) && in) {
    stroke_to(fx, fy);
  } else if (event == cv::EVENT_LBUTTONUP) {
    stroke_end();
  } else if (event == cv::EVENT_RBUTTONDOWN) {
    undo();
  }
}

bool CalibrationSession::on_key(int key) {
  if (key < 0) return true;
  key &= 0xff;
  if (key >= '1' && key <= '8') {
    cls_ = static_cast<ColourClass>(key - '1');
    message_ = "painting " + std::string(to_string(cls_));
  } else if (key == '[' || key == ']') {
    set_brush(brush_ + (key == ']' ? 1 : -1));
    message_ = "brush " + std::to_string(brush_);
  } else if (key == 'n' || key == 'p') {
    select(cur_ + (key == 'n' ? 1 : -1));
    message_.clear();
  } else if (key == 'u') {
    undo();
    message_ = "undone";
  } else if (key == 'f') {
    auto r = fit();
    message_ = r ? "fitted " + std::to_string((*r)->classes.size()) + " classes, " + std::to_string((*r)->warnings.size()) + " warnings"
                 : "fit failed: " + r.error().message;
  } else if (key == 'w') {
    if (o_.patches_out.empty()) {
      message_ = "no patches file given (--patches-out)";
    } else {
      auto r = save_patches(patches_, o_.patches_out);
      message_ = r ? "patches written to " + o_.patches_out : r.error().message;
    }
  } else if (key == 's') {
    if (!fit_) {
      message_ = "nothing fitted yet (press f)";
    } else if (o_.colours_out.empty()) {
      message_ = "no colours file given (--out)";
    } else {
      auto r = save_colour_config(fit_->config, o_.colours_out);
      message_ = r ? "colours written to " + o_.colours_out : r.error().message;
    }
  } else if (key == 'q' || key == 27) {
    return false;
  }
  return true;
}

}  // namespace reflex::vision::calibrate
