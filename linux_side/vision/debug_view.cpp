// Debug view rendering with OpenCV drawing.
#include "linux_side/vision/debug_view.hpp"

#include <cstdlib>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace reflex::vision {

namespace {
// Display colours (BGR) per class, in ColourClass order.
const cv::Vec3b kClassBgr[kColourClassCount] = {
    {0, 128, 255}, {40, 140, 40}, {255, 255, 255}, {200, 60, 20}, {20, 210, 235}, {0, 0, 0}, {220, 200, 0}, {200, 0, 220}};
const cv::Vec3b kNone{70, 70, 70};

Result<void> check_view(const ImageView& f) {
  if (f.format != PixelFormat::yuyv) return fail(Errc::unsupported, "debug view: only YUYV frames");
  if (const auto e = f.check(); e != ImageError::ok) return fail(Errc::invalid_argument, std::string("debug view: ") + to_string(e));
  return {};
}
}  // namespace

Result<cv::Mat> to_bgr(const ImageView& f) {
  if (auto r = check_view(f); !r) return Unexpected<Error>{r.error()};
  const cv::Mat yuyv(f.height, f.width, CV_8UC2, const_cast<std::uint8_t*>(f.data), static_cast<std::size_t>(f.stride));
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  return bgr;
}

Result<cv::Mat> classified_bgr(const ImageView& f, const ColourTable& t) {
  if (auto r = check_view(f); !r) return Unexpected<Error>{r.error()};
  cv::Mat out(f.height, f.width, CV_8UC3);
  std::vector<ClassMask> row(static_cast<std::size_t>(f.width));
  for (int y = 0; y < f.height; ++y) {
    t.classify_yuyv_row(f.row(y), f.width, row.data());
    auto* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < f.width; ++x) {
      const ClassMask m = row[static_cast<std::size_t>(x)];
      o[x] = m ? kClassBgr[__builtin_ctz(m)] : kNone;
    }
  }
  return out;
}

Result<cv::Mat> render_debug(const ImageView& f, const ColourTable& t, const DebugScene& s) {
  auto bgr = to_bgr(f);
  if (!bgr) return bgr;
  auto cls = classified_bgr(f, t);
  if (!cls) return cls;
  const int k = f.width < 400 ? 2 : 1;
  cv::Mat left, right;
  cv::resize(*bgr, left, {}, k, k, cv::INTER_NEAREST);
  cv::resize(*cls, right, {}, k, k, cv::INTER_NEAREST);
  auto P = [k](float u, float v) { return cv::Point(static_cast<int>((u + 0.5f) * static_cast<float>(k)), static_cast<int>((v + 0.5f) * static_cast<float>(k))); };
  for (cv::Mat* m : {&left, &right}) {
    if (s.scan) {
      for (int r = 0; r < s.scan->rays(); ++r) {
        const auto* b = s.scan->ray_begin(r);
        const auto* e = s.scan->ray_end(r);
        if (b == e) continue;
        cv::line(*m, P(b->x, b->y), P((e - 1)->x, (e - 1)->y), {160, 160, 160}, 1, cv::LINE_AA);
      }
    }
    if (s.obstacles) {
      for (int i = 0; i < s.obstacles->n_sectors; ++i) {
        const auto& sec = s.obstacles->sectors[static_cast<std::size_t>(i)];
        if (!sec.found) continue;
        cv::circle(*m, P(sec.u, sec.v), 3 * k, {0, 0, 255}, cv::FILLED);
        char txt[32];
        std::snprintf(txt, sizeof txt, s.obstacles->metric ? "%.2fm" : "%.0fpx", static_cast<double>(sec.distance_m));
        cv::putText(*m, txt, P(sec.u, sec.v) + cv::Point(4, -4), cv::FONT_HERSHEY_PLAIN, 0.8, {0, 0, 255}, 1);
      }
    }
    if (s.lines) {
      for (int i = 0; i < s.lines->n_points; ++i) {
        const auto& lp = s.lines->points[static_cast<std::size_t>(i)];
        const cv::Scalar c = lp.kind == LineKind::straight ? cv::Scalar(255, 0, 255) : lp.kind == LineKind::curved ? cv::Scalar(255, 255, 0) : cv::Scalar(128, 128, 128);
        cv::circle(*m, P(lp.u, lp.v), 2 * k, c, cv::FILLED);
      }
    }
    for (const auto& o : s.objects) {
      if (!o.result.found) continue;
      const auto& r = o.result;
      cv::rectangle(*m, cv::Rect(r.bx * k, r.by * k, std::max(1, r.bw) * k, std::max(1, r.bh) * k), {0, 255, 255}, 1);
      cv::drawMarker(*m, P(r.u, r.v), {0, 0, 255}, cv::MARKER_CROSS, 6 * k, 1);
      char txt[96];
      if (r.on_ground)
        std::snprintf(txt, sizeof txt, "%s %.2fm c%.2f", o.label.c_str(), static_cast<double>(r.distance_m), static_cast<double>(r.confidence));
      else
        std::snprintf(txt, sizeof txt, "%s c%.2f", o.label.c_str(), static_cast<double>(r.confidence));
      cv::putText(*m, txt, cv::Point(r.bx * k, std::max(10, r.by * k - 3)), cv::FONT_HERSHEY_PLAIN, 0.9, {0, 255, 255}, 1);
    }
  }
  if (!s.caption.empty()) cv::putText(left, s.caption, {4, 14}, cv::FONT_HERSHEY_PLAIN, 1.0, {255, 255, 255}, 1);
  cv::Mat out;
  cv::hconcat(left, right, out);
  return out;
}

Result<void> write_png(const cv::Mat& image, const std::string& path) {
  try {
    if (!cv::imwrite(path, image)) return fail(Errc::io, "cannot write PNG " + path + " (does the folder exist?)");
  } catch (const cv::Exception& e) {
    return fail(Errc::io, "cannot write PNG " + path + ": " + e.what());
  }
  return {};
}

std::optional<DebugWindow> DebugWindow::open_if_display(const std::string& title) {
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d) return std::nullopt;
  try {
    cv::namedWindow(title, cv::WINDOW_AUTOSIZE);
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  return DebugWindow(title);
}

int DebugWindow::show(const cv::Mat& image, int wait_ms) {
  cv::imshow(title_, image);
  return cv::waitKey(wait_ms);
}

}  // namespace reflex::vision
