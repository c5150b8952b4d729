// White balance and exposure advice from the line and field samples.
#include "linux_side/vision/calibrate/guidance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "linux_side/vision/stats.hpp"

namespace reflex::vision::calibrate {

Guidance guidance(const std::vector<ClassSamples>& samples, capture::ColourRange range, const std::map<std::string, int>& current) {
  Guidance g;
  const double y_top = range == capture::ColourRange::studio ? 235 : 255;
  const double y_black = range == capture::ColourRange::studio ? 16 : 0;
  for (const auto& s : samples) {
    if (s.yuv.empty() || s.none) continue;
    std::vector<double> y, u, v;
    std::size_t clipped = 0;
    for (const auto& c : s.yuv) {
      y.push_back(c.y), u.push_back(c.u), v.push_back(c.v);
      clipped += c.y >= y_top - 1 ? 1 : 0;
    }
    if (s.cls == ColourClass::line) {
      g.have_line = true;
      g.line_y = median(y);
      g.line_u = median(u);
      g.line_v = median(v);
      g.line_clipped = static_cast<double>(clipped) / static_cast<double>(s.yuv.size());
    } else if (s.cls == ColourClass::field) {
      g.have_field = true;
      g.field_y = median(y);
    }
  }
  auto advise = [&](const std::string& control, const std::string& why, double factor, double step) {
    Advice a{control, why, 0, false, 0, false};
    if (auto it = current.find(control); it != current.end()) {
      a.current = it->second;
      a.has_current = true;
      a.suggested = static_cast<int>(std::lround(step != 0 ? it->second + step : it->second * factor));
      a.has_suggestion = a.suggested != a.current;
    }
    g.advice.push_back(a);
  };
  char b[160];
  if (g.have_line) {
    // White balance: a warm cast (V > U) means the camera assumes warmer light than there is.
    const double cast = (g.line_v - 128) - (g.line_u - 128);
    if (std::abs(cast) > 6) {
      std::snprintf(b, sizeof b, "white lines are %s (V - U = %+.0f): %s the white-balance temperature", cast > 0 ? "reddish" : "bluish",
                    cast, cast > 0 ? "lower" : "raise");
      advise("white_balance", b, 1.0, cast > 0 ? -std::min(1500.0, 40.0 * std::abs(cast)) : std::min(1500.0, 40.0 * std::abs(cast)));
    }
    if (g.line_clipped > 0.05 || g.line_y >= y_top - 2) {
      std::snprintf(b, sizeof b, "%.0f%% of the line pixels are clipped at Y = %.0f: less exposure (or gain)", 100 * g.line_clipped, y_top);
      advise("exposure", b, 0.75, 0);
    } else if (g.line_y < y_black + 0.6 * (y_top - y_black)) {
      const double want = y_black + 0.8 * (y_top - y_black);
      std::snprintf(b, sizeof b, "white lines only reach Y = %.0f (aim at about %.0f): more exposure", g.line_y, want);
      advise("exposure", b, std::min(2.0, (want - y_black) / std::max(1.0, g.line_y - y_black)), 0);
    }
  }
  if (g.have_field && g.field_y < y_black + 0.18 * (y_top - y_black)) {
    std::snprintf(b, sizeof b, "the carpet is dark (Y = %.0f): more exposure, or gain if the exposure would blur motion", g.field_y);
    advise("gain", b, 1.3, 0);
  }
  return g;
}

std::string guidance_text(const Guidance& g, const std::string& camera) {
  std::string s;
  char b[200];
  if (g.have_line) {
    std::snprintf(b, sizeof b, "lines: Y %.0f, U %.0f, V %.0f (grey is U = V = 128), clipped %.1f%%\n", g.line_y, g.line_u, g.line_v,
                  100 * g.line_clipped);
    s += b;
  } else {
    s += "lines: no samples (paint some line to get white-balance and exposure advice)\n";
  }
  if (g.have_field) {
    std::snprintf(b, sizeof b, "carpet: Y %.0f\n", g.field_y);
    s += b;
  }
  if (g.advice.empty()) {
    s += "camera set-up: nothing to change\n";
    return s;
  }
  std::string snippet;
  for (const auto& a : g.advice) {
    s += "advice: " + a.control + ": " + a.why;
    if (a.has_current) s += " (now " + std::to_string(a.current) + (a.has_suggestion ? ", try " + std::to_string(a.suggested) : "") + ")";
    s += "\n";
    if (a.has_suggestion) snippet += (snippet.empty() ? "" : ", ") + a.control + ": " + std::to_string(a.suggested);
  }
  if (!snippet.empty()) s += "  config/robot.yaml: cameras: " + camera + ": controls: {" + snippet + "}\n";
  return s;
}

}  // namespace reflex::vision::calibrate
