// Vision keys of a camera file (cv::FileStorage), self-mask images.
#include "linux_side/vision/camera_vision.hpp"

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace reflex::vision {
namespace {

std::string relative_to(const std::string& file, const std::string& p) {
  namespace fs = std::filesystem;
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(file).parent_path() / p).string();
}

Unexpected<Error> bad(const std::string& file, const std::string& key, const std::string& what) {
  return fail(Errc::parse, file + ": " + key + ": " + what);
}

Result<std::pair<double, double>> pair_of(const std::string& file, const cv::FileNode& n, const std::string& key) {
  if (!n.isSeq() || n.size() != 2 || !(n[0].isReal() || n[0].isInt()) || !(n[1].isReal() || n[1].isInt()))
    return bad(file, key, "expected [a, b] (two numbers)");
  return std::pair{static_cast<double>(n[0]), static_cast<double>(n[1])};
}

Result<ClassMask> classes_of(const std::string& file, const cv::FileNode& n, const std::string& key) {
  if (!n.isSeq()) return bad(file, key, "expected a list of colour classes, e.g. [field, line, ball]");
  ClassMask m = 0;
  for (const auto& e : n) {
    ColourClass c{};
    if (!e.isString() || !colour_class_from_name(static_cast<std::string>(e), c))
      return bad(file, key, "'" + (e.isString() ? static_cast<std::string>(e) : std::string("?")) + "' is not a colour class");
    m = static_cast<ClassMask>(m | bit(c));
  }
  return m;
}

Result<void> read_scan(const std::string& file, const cv::FileNode& s, ScanParams& p) {
  const std::string k = "obstacle_scan.";
  if (!s.isMap()) return bad(file, "obstacle_scan", "expected a mapping");
  for (const auto& node : s) {
    const std::string name = node.name();
    if (name == "centre" || name == "radius" || name == "angles_deg") {
      auto pr = pair_of(file, node, k + name);
      if (!pr) return Unexpected<Error>{pr.error()};
      const auto a = static_cast<float>(pr->first), b = static_cast<float>(pr->second);
      if (name == "centre") p.centre_u = a, p.centre_v = b;
      if (name == "radius") p.r_min = a, p.r_max = b;
      if (name == "angles_deg") p.angle_from_deg = a, p.angle_to_deg = b;
    } else if (name == "free_margin") {
      std::vector<double> v;
      if (node.isSeq())
        for (const auto& e : node) v.push_back(e.isReal() || e.isInt() ? static_cast<double>(e) : -1.0);
      if (v.size() != 3 || v[0] < 0 || v[1] < 0 || v[2] < 0 || v[2] >= 90)
        return bad(file, k + name, "expected [y, m, p_deg]: three numbers >= 0 (the phase margin < 90 degrees)");
      p.free_margin_y = static_cast<float>(v[0]), p.free_margin_m = static_cast<float>(v[1]), p.free_margin_p_deg = static_cast<float>(v[2]);
    } else if (name == "rays" || name == "sectors") {
      if (!node.isInt()) return bad(file, k + name, "expected an integer");
      (name == "rays" ? p.rays : p.sectors) = static_cast<int>(node);
    } else if (name == "min_run" || name == "min_width" || name == "max_distance_m" || name == "mask_margin") {
      if (!node.isReal() && !node.isInt()) return bad(file, k + name, "expected a number");
      (name == "min_run" ? p.min_run : name == "min_width" ? p.min_width : name == "mask_margin" ? p.mask_margin : p.max_distance_m) =
          static_cast<float>(static_cast<double>(node));
    } else if (name == "obstacle") {
      const std::string v = node.isString() ? static_cast<std::string>(node) : std::string();
      if (v == "not_free") {
        p.rule = ScanParams::Rule::not_free;
      } else if (v == "classes") {
        p.rule = ScanParams::Rule::classes;
      } else {
        return bad(file, k + name, "'" + v + "' is not not_free or classes");
      }
    } else if (name == "free_classes" || name == "obstacle_classes") {
      auto m = classes_of(file, node, k + name);
      if (!m) return Unexpected<Error>{m.error()};
      (name == "free_classes" ? p.free_classes : p.obstacle_classes) = *m;
    } else {
      return bad(file, k + name, "unknown key (expected centre, radius, angles_deg, rays, sectors, min_run, min_width, max_distance_m, "
                                 "mask_margin, obstacle, free_classes, free_margin, obstacle_classes)");
    }
  }
  return {};
}

Result<void> read_ball(const std::string& file, const cv::FileNode& s, BallParams& p) {
  const std::string k = "ball_search.";
  if (!s.isMap()) return bad(file, "ball_search", "expected a mapping");
  struct Key {
    const char* name;
    float BallParams::*member;
    float lo, hi;
  };
  static const Key keys[] = {
      {"radius_m", &BallParams::radius_m, 0.01f, 1.f},           {"grid_step", &BallParams::grid_step, 0.1f, 4.f},
      {"min_radius_px", &BallParams::min_radius_px, 0.5f, 50.f},  {"max_distance_m", &BallParams::max_distance_m, 0.f, 100.f},
      {"min_size_ratio", &BallParams::min_size_ratio, 0.05f, 1.f}, {"max_size_ratio", &BallParams::max_size_ratio, 1.f, 10.f},
      {"max_roundness", &BallParams::max_roundness, 0.f, 1.f},    {"min_fill", &BallParams::min_fill, 0.f, 1.f},
      {"max_inner_field", &BallParams::max_inner_field, 0.f, 1.f}, {"max_ring_ball", &BallParams::max_ring_ball, 0.f, 1.f},
      {"min_ring_floor", &BallParams::min_ring_floor, 0.f, 1.f},
      {"stand_gap_m", &BallParams::stand_gap_m, 0.f, 5.f},        {"min_aspect", &BallParams::min_aspect, 0.f, 1.f},
      {"min_area_ratio", &BallParams::min_area_ratio, 0.f, 1.f},  {"min_colour_depth", &BallParams::min_colour_depth, 0.f, 1.f},
      {"tiny_radius_px", &BallParams::tiny_radius_px, 0.f, 50.f}, {"tiny_min_score", &BallParams::tiny_min_score, 0.f, 1.f},
      {"min_score", &BallParams::min_score, 0.f, 1.f},            {"max_pixels_fraction", &BallParams::max_pixels_fraction, 0.01f, 1.f},
      {"denoise_sigma", &BallParams::denoise_sigma, 0.f, 255.f},  {"track_reach", &BallParams::track_reach, 0.f, 1.f},
      {"track_score", &BallParams::track_score, 0.f, 1.f},        {"blend_min_share", &BallParams::blend_min_share, 0.f, 1.f},
      {"blend_min_m", &BallParams::blend_min_m, 0.f, 1.f},        {"enough_score", &BallParams::enough_score, 0.f, 2.f}};
  for (const auto& node : s) {
    const std::string name = node.name();
    if (name == "max_candidates") {
      if (!node.isInt() || static_cast<int>(node) < 1 || static_cast<int>(node) > 64) return bad(file, k + name, "expected an integer 1..64");
      p.max_candidates = static_cast<int>(node);
      continue;
    }
    const Key* key = nullptr;
    for (const auto& c : keys)
      if (name == c.name) key = &c;
    if (!key) {
      std::string known = "max_candidates";
      for (const auto& c : keys) known += std::string(", ") + c.name;
      return bad(file, k + name, "unknown key (expected " + known + ")");
    }
    if (!node.isReal() && !node.isInt()) return bad(file, k + name, "expected a number");
    const auto v = static_cast<float>(static_cast<double>(node));
    if (!(v >= key->lo && v <= key->hi))
      return bad(file, k + name, std::to_string(v) + " is outside " + std::to_string(key->lo) + ".." + std::to_string(key->hi));
    p.*(key->member) = v;
  }
  return {};
}

}  // namespace

Result<CameraVision> load_camera_vision(const std::string& file, int width, int height) {
  if (!std::filesystem::exists(file)) return fail(Errc::not_found, file + ": no such camera file");
  CameraVision out;
  out.file = file;
  out.width = width;
  out.height = height;
  try {
    cv::FileStorage fs(file, cv::FileStorage::READ);
    if (!fs.isOpened()) return fail(Errc::parse, file + ": cannot be read as an OpenCV FileStorage file");
    if (const auto n = fs["colour_range"]; !n.empty()) {
      const auto r = n.isString() ? capture::colour_range_from_name(static_cast<std::string>(n)) : std::nullopt;
      if (!r) return bad(file, "colour_range", "expected studio or full");
      out.range = *r;
    }
    if (const auto n = fs["colours"]; !n.empty()) {
      if (!n.isString()) return bad(file, "colours", "expected a file name");
      out.colours = relative_to(file, static_cast<std::string>(n));
    }
    if (const auto n = fs["self_mask"]; !n.empty()) {
      if (!n.isString()) return bad(file, "self_mask", "expected a file name");
      out.self_mask_file = relative_to(file, static_cast<std::string>(n));
    }
    if (const auto n = fs["obstacle_scan"]; !n.empty()) {
      if (auto r = read_scan(file, n, out.scan); !r) return Unexpected<Error>{r.error()};
      out.has_scan = true;
    } else {
      out.warnings.push_back(file + ": no obstacle_scan section: the obstacle scan uses its built-in geometry");
    }
    if (const auto n = fs["ball_search"]; !n.empty()) {
      if (auto r = read_ball(file, n, out.ball); !r) return Unexpected<Error>{r.error()};
      out.has_ball = true;
    }
  } catch (const cv::Exception& e) {
    return fail(Errc::parse, file + ": malformed OpenCV FileStorage file: " + e.msg);
  }
  if (!out.self_mask_file.empty()) {
    auto m = load_self_mask(out.self_mask_file, width, height);
    if (!m) return fail(m.error().code, file + ": self_mask: " + m.error().message);
    out.self_mask = std::move(*m);
  }
  return out;
}

Result<std::vector<std::uint8_t>> load_self_mask(const std::string& png, int width, int height) {
  if (!std::filesystem::exists(png)) return fail(Errc::not_found, png + ": no such self-mask image (make one with reflex-calibrate --mask-out)");
  cv::Mat m = cv::imread(png, cv::IMREAD_GRAYSCALE);
  if (m.empty()) return fail(Errc::parse, png + ": not an image OpenCV can read");
  if (m.cols * height != m.rows * width)
    return fail(Errc::size_mismatch, png + ": " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                                         " has another aspect ratio than the frames (" + std::to_string(width) + "x" +
                                         std::to_string(height) + ")");
  if (m.cols != width || m.rows != height) cv::resize(m, m, cv::Size(width, height), 0, 0, cv::INTER_NEAREST);
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out[static_cast<std::size_t>(y * width + x)] = m.at<std::uint8_t>(y, x) > 127 ? 1 : 0;
  return out;
}

Result<void> save_self_mask(const std::vector<std::uint8_t>& mask, int width, int height, const std::string& png) {
  if (mask.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height))
    return fail(Errc::invalid_argument, png + ": mask size does not match " + std::to_string(width) + "x" + std::to_string(height));
  cv::Mat m(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) m.at<std::uint8_t>(y, x) = mask[static_cast<std::size_t>(y * width + x)] ? 255 : 0;
  try {
    if (!cv::imwrite(png, m)) return fail(Errc::io, png + ": cannot write");
  } catch (const cv::Exception& e) {
    return fail(Errc::io, png + ": " + e.msg);
  }
  return {};
}

}  // namespace reflex::vision
