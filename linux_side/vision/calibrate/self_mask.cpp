// Self-mask learning from an empty-field recording.
#include "linux_side/vision/calibrate/self_mask.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace reflex::vision::calibrate {

SelfMaskBuilder::SelfMaskBuilder(int w, int h, const ColourTable& t, const geometry::GroundModel* g, SelfMaskOptions o)
    : w_(w), h_(h), table_(&t), ground_(g), o_(o),
      count_(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0),
      eligible_(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 1),
      free_(static_cast<ClassMask>(bit(ColourClass::field) | bit(ColourClass::line) | bit(t.ball_class()))) {
  if (!g) return;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      geometry::GroundPos p;
      const bool floor = g->to_ground(static_cast<float>(x), static_cast<float>(y), 0.f, p);
      const bool near = o.max_distance_m <= 0 || std::hypot(p.x, p.y) <= o.max_distance_m;
      eligible_[static_cast<std::size_t>(y * w + x)] = floor && near ? 1 : 0;
    }
}

bool SelfMaskBuilder::add(const ImageView& f) {
  if (f.check(PixelFormat::yuyv, w_, h_) != ImageError::ok || frames_ == 65535) return false;
  for (int y = 0; y < h_; ++y) {
    const std::uint8_t* row = f.row(y);
    for (int x = 0; x < w_; ++x)
      if (!(table_->at(row, x) & free_)) ++count_[static_cast<std::size_t>(y * w_ + x)];
  }
  ++frames_;
  return true;
}

std::vector<std::uint8_t> SelfMaskBuilder::mask() const {
  cv::Mat m(h_, w_, CV_8UC1, cv::Scalar(0));
  const double need = o_.min_share * frames_;
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x) {
      const auto i = static_cast<std::size_t>(y * w_ + x);
      if (frames_ > 0 && eligible_[i] && count_[i] >= need) m.at<std::uint8_t>(y, x) = 255;
    }
  const int g = std::max(1, static_cast<int>(std::lround(o_.grow * h_)));
  cv::dilate(m, m, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * g + 1, 2 * g + 1)));
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w_) * static_cast<std::size_t>(h_));
  for (int y = 0; y < h_; ++y)
    for (int x = 0; x < w_; ++x) out[static_cast<std::size_t>(y * w_ + x)] = m.at<std::uint8_t>(y, x) ? 1 : 0;
  return out;
}

double SelfMaskBuilder::coverage(const std::vector<std::uint8_t>& mask) {
  if (mask.empty()) return 0;
  std::size_t n = 0;
  for (auto v : mask) n += v ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(mask.size());
}

}  // namespace reflex::vision::calibrate
