// Patch files (yaml-cpp) and their rasterisation (OpenCV drawing).
#include "linux_side/vision/calibrate/patches.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <opencv2/imgproc.hpp>

namespace reflex::vision::calibrate {
namespace {

std::string at(const std::string& src, const YAML::Node& n) {
  const auto m = n.Mark();
  return src + ":" + std::to_string(m.line >= 0 ? m.line + 1 : 0);
}
Unexpected<Error> bad(const std::string& where, const std::string& key, const std::string& what) {
  return fail(Errc::parse, where + ": " + key + ": " + what);
}

Result<std::vector<double>> numbers(const std::string& src, const YAML::Node& n, const std::string& key, std::size_t count) {
  if (!n.IsSequence() || n.size() != count) return bad(at(src, n), key, "expected " + std::to_string(count) + " numbers");
  std::vector<double> v;
  try {
    for (const auto& e : n) v.push_back(e.as<double>());
  } catch (const YAML::Exception&) {
    return bad(at(src, n), key, "expected numbers");
  }
  return v;
}

Result<std::vector<std::array<double, 2>>> point_list(const std::string& src, const YAML::Node& n, const std::string& key,
                                                      std::size_t min) {
  if (!n.IsSequence() || n.size() < min) return bad(at(src, n), key, "expected at least " + std::to_string(min) + " [x, y] points");
  std::vector<std::array<double, 2>> v;
  for (const auto& e : n) {
    auto p = numbers(src, e, key, 2);
    if (!p) return Unexpected<Error>{p.error()};
    v.push_back({(*p)[0], (*p)[1]});
  }
  return v;
}

Result<Patch> read_patch(const std::string& src, const YAML::Node& n, std::size_t index) {
  const std::string key = "patches[" + std::to_string(index) + "]";
  if (!n.IsMap()) return bad(at(src, n), key, "expected {class, frame, rect|circle|polygon|brush}");
  Patch p;
  p.line = n.Mark().line + 1;
  int shapes = 0;
  bool has_class = false;
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    const auto& v = kv.second;
    if (k == "class") {
      if (v.as<std::string>() == "none") {
        p.none = true;
      } else if (!colour_class_from_name(v.as<std::string>(), p.cls)) {
        return bad(at(src, v), key + ".class", "'" + v.as<std::string>() + "' is not a colour class (or none)");
      }
      has_class = true;
    } else if (k == "frame") {
      try {
        p.frame = v.as<int>();
      } catch (const YAML::Exception&) {
        return bad(at(src, v), key + ".frame", "expected a frame number");
      }
      if (p.frame < 0) return bad(at(src, v), key + ".frame", "must be >= 0");
    } else if (k == "rect") {
      auto r = numbers(src, v, key + ".rect", 4);
      if (!r) return Unexpected<Error>{r.error()};
      p.shape = Patch::Shape::rect;
      p.points = {{(*r)[0], (*r)[1]}, {(*r)[2], (*r)[3]}};
      ++shapes;
    } else if (k == "circle") {
      auto c = numbers(src, v, key + ".circle", 3);
      if (!c) return Unexpected<Error>{c.error()};
      p.shape = Patch::Shape::circle;
      p.points = {{(*c)[0], (*c)[1]}};
      p.radius = (*c)[2];
      if (!(p.radius > 0)) return bad(at(src, v), key + ".circle", "radius must be > 0");
      ++shapes;
    } else if (k == "polygon") {
      auto pts = point_list(src, v, key + ".polygon", 3);
      if (!pts) return Unexpected<Error>{pts.error()};
      p.shape = Patch::Shape::polygon;
      p.points = std::move(*pts);
      ++shapes;
    } else if (k == "brush") {
      if (!v.IsMap() || !v["points"] || !v["radius"]) return bad(at(src, v), key + ".brush", "expected {radius: r, points: [[x, y], ...]}");
      auto pts = point_list(src, v["points"], key + ".brush.points", 1);
      if (!pts) return Unexpected<Error>{pts.error()};
      p.shape = Patch::Shape::brush;
      p.points = std::move(*pts);
      try {
        p.radius = v["radius"].as<double>();
      } catch (const YAML::Exception&) {
        return bad(at(src, v), key + ".brush.radius", "expected a number");
      }
      if (!(p.radius > 0)) return bad(at(src, v), key + ".brush.radius", "must be > 0");
      ++shapes;
    } else {
      return bad(at(src, kv.first), key + "." + k, "unknown key (expected class, frame, rect, circle, polygon, brush)");
    }
  }
  if (!has_class) return bad(at(src, n), key, "missing class");
  if (shapes != 1) return bad(at(src, n), key, "needs exactly one of rect, circle, polygon, brush");
  return p;
}

}  // namespace

int PatchSet::last_frame() const noexcept {
  int f = -1;
  for (const auto& p : patches) f = std::max(f, p.frame);
  return f;
}

void PatchSet::rasterise(int frame, int w, int h, PatchPixels& out) const {
  for (auto& v : out) v.clear();
  cv::Mat lab(h, w, CV_8UC1, cv::Scalar(0));
  const double sx = static_cast<double>(w) / width, sy = static_cast<double>(h) / height;
  auto P = [&](const std::array<double, 2>& q) {
    return cv::Point(static_cast<int>(std::lround(q[0] * sx)), static_cast<int>(std::lround(q[1] * sy)));
  };
  for (const auto& p : patches) {
    if (p.frame != frame) continue;
    const cv::Scalar c(static_cast<double>((p.none ? kNonePatch : static_cast<int>(p.cls)) + 1));
    switch (p.shape) {
      case Patch::Shape::rect: cv::rectangle(lab, P(p.points[0]), P(p.points[1]), c, cv::FILLED); break;
      case Patch::Shape::circle:
        cv::circle(lab, P(p.points[0]), std::max(1, static_cast<int>(std::lround(p.radius * sx))), c, cv::FILLED);
        break;
      case Patch::Shape::polygon: {
        std::vector<cv::Point> poly;
        for (const auto& q : p.points) poly.push_back(P(q));
        cv::fillPoly(lab, std::vector<std::vector<cv::Point>>{poly}, c);
        break;
      }
      case Patch::Shape::brush: {
        const int r = std::max(1, static_cast<int>(std::lround(p.radius * sx)));
        for (std::size_t i = 0; i < p.points.size(); ++i) {
          cv::circle(lab, P(p.points[i]), r, c, cv::FILLED);
          if (i > 0) cv::line(lab, P(p.points[i - 1]), P(p.points[i]), c, 2 * r + 1);
        }
        break;
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    const auto* row = lab.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x)
      if (row[x]) out[static_cast<std::size_t>(row[x] - 1)].push_back(static_cast<std::uint32_t>(y * w + x));
  }
}

Result<PatchSet> parse_patches(const std::string& text, const std::string& src) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return fail(Errc::parse, src + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) return fail(Errc::parse, src + ": expected a mapping with version, size, patches");
  PatchSet ps;
  ps.source = src;
  try {
    for (const auto& kv : root) {
      const auto k = kv.first.as<std::string>();
      if (k == "version") {
        if (kv.second.as<int>() != 1) return bad(at(src, kv.second), "version", "expected 1");
      } else if (k == "size") {
        auto s = numbers(src, kv.second, "size", 2);
        if (!s) return Unexpected<Error>{s.error()};
        ps.width = static_cast<int>((*s)[0]);
        ps.height = static_cast<int>((*s)[1]);
        if (ps.width <= 0 || ps.height <= 0) return bad(at(src, kv.second), "size", "must be positive");
      } else if (k == "patches") {
        if (!kv.second.IsSequence()) return bad(at(src, kv.second), "patches", "expected a list");
        std::size_t i = 0;
        for (const auto& n : kv.second) {
          auto p = read_patch(src, n, i++);
          if (!p) return Unexpected<Error>{p.error()};
          ps.patches.push_back(std::move(*p));
        }
      } else {
        return bad(at(src, kv.first), k, "unknown key (expected version, size, patches)");
      }
    }
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, src + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return ps;
}

Result<PatchSet> load_patches(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Unexpected<Error>{errno_error(Errc::not_found, "cannot open patches file " + path)};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_patches(ss.str(), path);
}

std::string to_yaml(const PatchSet& ps) {
  std::string s = "# Calibration patches (reflex-calibrate): areas showing one colour class, per frame.\n";
  char b[160];
  std::snprintf(b, sizeof b, "version: 1\nsize: [%d, %d]\npatches:\n", ps.width, ps.height);
  s += b;
  for (const auto& p : ps.patches) {
    std::snprintf(b, sizeof b, "  - {class: %s, frame: %d, ", p.none ? "none" : std::string(to_string(p.cls)).c_str(), p.frame);
    s += b;
    auto pt = [](const std::array<double, 2>& q) {
      char c[64];
      std::snprintf(c, sizeof c, "[%g, %g]", q[0], q[1]);
      return std::string(c);
    };
    switch (p.shape) {
      case Patch::Shape::rect:
        std::snprintf(b, sizeof b, "rect: [%g, %g, %g, %g]}\n", p.points[0][0], p.points[0][1], p.points[1][0], p.points[1][1]);
        s += b;
        break;
      case Patch::Shape::circle:
        std::snprintf(b, sizeof b, "circle: [%g, %g, %g]}\n", p.points[0][0], p.points[0][1], p.radius);
        s += b;
        break;
      case Patch::Shape::polygon:
      case Patch::Shape::brush: {
        std::string list;
        for (const auto& q : p.points) list += (list.empty() ? "" : ", ") + pt(q);
        if (p.shape == Patch::Shape::polygon) {
          s += "polygon: [" + list + "]}\n";
        } else {
          std::snprintf(b, sizeof b, "brush: {radius: %g, points: [", p.radius);
          s += b + list + "]}}\n";
        }
        break;
      }
    }
  }
  return s;
}

Result<void> save_patches(const PatchSet& p, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) return Unexpected<Error>{errno_error(Errc::io, "write " + tmp)};
    f << to_yaml(p);
    if (!f.flush()) return Unexpected<Error>{errno_error(Errc::io, "write " + tmp)};
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return Unexpected<Error>{errno_error(Errc::io, "rename " + tmp + " -> " + path)};
  return {};
}

}  // namespace reflex::vision::calibrate
