// Loaders for config/field.yaml and config/sim.yaml (yaml-cpp), with file:line: key: errors.
#include "linux_side/sim/config.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>

#include <yaml-cpp/yaml.h>

#include "linux_side/sim/truth.hpp"

namespace reflex::sim {
namespace {

std::string at(const std::string& file, const YAML::Node& n, const std::string& key) {
  const auto m = n.Mark();
  return file + (m.line >= 0 ? ":" + std::to_string(m.line + 1) : std::string()) + ": " + key + ": ";
}

// Reads an optional number at section[key] into out, checking `ok`.
struct Reader {
  const std::string& file;
  Result<void> num(const YAML::Node& sec, const std::string& sec_name, const char* key, double& out,
                   const std::function<bool(double)>& ok, const char* rule) const {
    if (!sec || !sec[key]) return {};
    const YAML::Node n = sec[key];
    const std::string k = sec_name + "." + key;
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      return fail(Errc::parse, at(file, n, k) + "'" + (n.IsScalar() ? n.Scalar() : std::string("?")) + "' is not a number");
    }
    if (!ok(v)) return fail(Errc::invalid_argument, at(file, n, k) + std::to_string(v) + " " + rule);
    out = v;
    return {};
  }
};

bool positive(double v) { return v > 0 && v < 1000; }
bool non_negative(double v) { return v >= 0 && v < 1000; }

Result<YAML::Node> read_yaml(const std::string& path) {
  if (!std::filesystem::exists(path)) return fail(Errc::not_found, path + ": no such file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

#define REFLEX_TRY(expr)                                      \
  do {                                                        \
    if (auto r_ = (expr); !r_) return Unexpected<Error>{r_.error()}; \
  } while (0)

Result<void> load_effects(const Reader& r, const YAML::Node& fx, EffectsSpec& e) {
  if (!fx.IsMap()) return fail(Errc::parse, at(r.file, fx, "effects") + "expected a mapping of effect to level");
  auto in = [](double lo, double hi) { return [lo, hi](double v) { return v >= lo && v <= hi; }; };
  struct Num {
    const char* key;
    double* out;
    double lo, hi;
  };
  const Num nums[] = {
      {"noise_sigma", &e.noise_sigma, 0, 50},          {"chroma_specks", &e.chroma_specks, 0, 0.2},
      {"illumination_gradient", &e.illumination_gradient, 0, 0.9}, {"vignetting", &e.vignetting, 0, 0.9},
      {"exposure_ms", &e.exposure_ms, 0.1, 200},        {"exposure", &e.exposure, 0.1, 4},
      {"white_balance_shift", &e.white_balance_shift, -0.5, 0.5}, {"ball_shading", &e.ball_shading, 0, 2},
      {"specular", &e.specular, 0, 2},                 {"ball_texture", &e.ball_texture, 0, 2},
      {"shadows", &e.shadows, 0, 2},                   {"carpet_variation", &e.carpet_variation, 0, 3},
      {"self_body", &e.self_body, 0, 2},               {"clutter", &e.clutter, 0, 3},
  };
  for (const auto& kv : fx) {
    const auto key = kv.first.as<std::string>();
    bool known = false;
    for (const auto& n : nums) {
      if (key != n.key) continue;
      known = true;
      char rule[64];
      std::snprintf(rule, sizeof rule, "must be in %g..%g", n.lo, n.hi);
      REFLEX_TRY(r.num(fx, "effects", n.key, *n.out, in(n.lo, n.hi), rule));
    }
    if (known) continue;
    if (key == "motion_blur") {
      // A level (0..3) or, as older files have it, true/false (= 1 / 0).
      const YAML::Node n = kv.second;
      bool b = false;
      if (YAML::convert<bool>::decode(n, b)) {
        e.motion_blur = b ? 1.0 : 0.0;
      } else {
        REFLEX_TRY(r.num(fx, "effects", "motion_blur", e.motion_blur, in(0, 3), "must be in 0..3 (or true/false)"));
      }
    } else if (key == "colour_range") {
      const auto v = kv.second.IsScalar() ? kv.second.Scalar() : std::string();
      if (const auto cr = capture::colour_range_from_name(v)) {
        e.colour_range = *cr;
      } else {
        return fail(Errc::invalid_argument, at(r.file, kv.second, "effects.colour_range") + "'" + v + "' is not studio or full");
      }
    } else {
      std::string list = "motion_blur, colour_range";
      for (const auto& n : nums) list += std::string(", ") + n.key;
      return fail(Errc::parse, at(r.file, kv.first, "effects." + key) + "unknown effect (known: " + list + ")");
    }
  }
  return {};
}

}  // namespace

Result<void> validate(const FieldSpec& f) {
  if (!(f.length > 0 && f.width > 0 && f.line_width > 0)) return fail(Errc::invalid_argument, "field: length, width and line_width must be > 0");
  if (f.goal_area_width >= f.width || f.penalty_area_width >= f.width)
    return fail(Errc::invalid_argument, "field: goal and penalty areas must be narrower than the field");
  if (f.centre_circle_radius * 2 >= f.width) return fail(Errc::invalid_argument, "field: centre circle wider than the field");
  if (f.goal_width >= f.width) return fail(Errc::invalid_argument, "goals.width: wider than the field");
  if (f.margin > 10) return fail(Errc::invalid_argument, "field.margin: more than 10 m");
  return {};
}

Result<void> validate(const SimSpec& s) {
  if (s.robots < 0 || s.robots > kMaxRobots)
    return fail(Errc::invalid_argument, "sim.robots: " + std::to_string(s.robots) + " is not in 0.." + std::to_string(kMaxRobots));
  if (s.kick_speed_min > s.kick_speed_max) return fail(Errc::invalid_argument, "sim.ball_kick_speed: min > max");
  if (s.kick_interval_min_s > s.kick_interval_max_s) return fail(Errc::invalid_argument, "sim.kick_interval_s: min > max");
  return {};
}

Result<FieldSpec> load_field(const std::string& path) {
  auto doc = read_yaml(path);
  if (!doc) return Unexpected<Error>{doc.error()};
  FieldSpec f;
  const Reader r{path};
  const YAML::Node fl = (*doc)["field"], g = (*doc)["goals"], p = (*doc)["corner_posts"], b = (*doc)["ball"];
  if (!fl) return fail(Errc::parse, path + ": field: missing section");
  REFLEX_TRY(r.num(fl, "field", "length", f.length, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "width", f.width, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "line_width", f.line_width, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "centre_circle_radius", f.centre_circle_radius, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "goal_area_depth", f.goal_area_depth, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "goal_area_width", f.goal_area_width, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "penalty_area_depth", f.penalty_area_depth, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "penalty_area_width", f.penalty_area_width, positive, "must be > 0"));
  REFLEX_TRY(r.num(fl, "field", "corner_arc_radius", f.corner_arc_radius, non_negative, "must be >= 0"));
  REFLEX_TRY(r.num(fl, "field", "margin", f.margin, non_negative, "must be >= 0"));
  REFLEX_TRY(r.num(g, "goals", "width", f.goal_width, positive, "must be > 0"));
  REFLEX_TRY(r.num(g, "goals", "height", f.goal_height, positive, "must be > 0"));
  REFLEX_TRY(r.num(g, "goals", "depth", f.goal_depth, positive, "must be > 0"));
  if (g && g["blue_side"]) {
    const auto s = g["blue_side"].as<std::string>("");
    if (s == "negative_x") {
      f.blue_at_negative_x = true;
    } else if (s == "positive_x") {
      f.blue_at_negative_x = false;
    } else {
      return fail(Errc::invalid_argument, at(path, g["blue_side"], "goals.blue_side") + "'" + s + "' is not negative_x or positive_x");
    }
  }
  REFLEX_TRY(r.num(p, "corner_posts", "radius", f.post_radius, positive, "must be > 0"));
  REFLEX_TRY(r.num(p, "corner_posts", "height", f.post_height, positive, "must be > 0"));
  REFLEX_TRY(r.num(p, "corner_posts", "offset", f.post_offset, non_negative, "must be >= 0"));
  REFLEX_TRY(r.num(b, "ball", "radius", f.ball_radius, positive, "must be > 0"));
  if (auto v = validate(f); !v) return fail(v.error().code, path + ": " + v.error().message);
  return f;
}

Result<SimSpec> load_sim(const std::string& path) {
  auto doc = read_yaml(path);
  if (!doc) return Unexpected<Error>{doc.error()};
  SimSpec s;
  const Reader r{path};
  const YAML::Node sim = (*doc)["sim"], fx = (*doc)["effects"];
  if (!sim) return fail(Errc::parse, path + ": sim: missing section");
  if (sim["seed"]) {
    try {
      s.seed = sim["seed"].as<std::uint64_t>();
    } catch (const YAML::Exception&) {
      return fail(Errc::parse, at(path, sim["seed"], "sim.seed") + "not a non-negative integer");
    }
  }
  auto str = [&](const char* key, std::string& out) -> Result<void> {
    if (!sim[key]) return {};
    if (!sim[key].IsScalar()) return fail(Errc::parse, at(path, sim[key], std::string("sim.") + key) + "not a path");
    out = sim[key].Scalar();
    return {};
  };
  REFLEX_TRY(str("field", s.field_path));
  REFLEX_TRY(str("front_camera", s.front_camera_path));
  REFLEX_TRY(str("omni_camera", s.omni_camera_path));
  double robots = s.robots;
  REFLEX_TRY(r.num(sim, "sim", "robots", robots, [](double v) { return v >= 0 && v <= kMaxRobots && v == static_cast<int>(v); },
                   ("must be an integer in 0.." + std::to_string(kMaxRobots)).c_str()));
  s.robots = static_cast<int>(robots);
  REFLEX_TRY(r.num(sim, "sim", "robot_radius", s.robot_radius, positive, "must be > 0"));
  REFLEX_TRY(r.num(sim, "sim", "robot_height", s.robot_height, positive, "must be > 0"));
  REFLEX_TRY(r.num(sim, "sim", "robot_speed", s.robot_speed, positive, "must be > 0"));
  REFLEX_TRY(r.num(sim, "sim", "other_robot_speed", s.other_robot_speed, non_negative, "must be >= 0"));
  REFLEX_TRY(r.num(sim, "sim", "ball_friction", s.ball_friction, non_negative, "must be >= 0"));
  auto range = [&](const char* key, double& lo, double& hi) -> Result<void> {
    if (!sim[key]) return {};
    const YAML::Node n = sim[key];
    const std::string k = std::string("sim.") + key;
    if (!n.IsSequence() || n.size() != 2) return fail(Errc::parse, at(path, n, k) + "expected [min, max]");
    try {
      lo = n[0].as<double>();
      hi = n[1].as<double>();
    } catch (const YAML::Exception&) {
      return fail(Errc::parse, at(path, n, k) + "expected two numbers");
    }
    if (!(lo >= 0) || !(hi >= lo)) return fail(Errc::invalid_argument, at(path, n, k) + "needs 0 <= min <= max");
    return {};
  };
  REFLEX_TRY(range("ball_kick_speed", s.kick_speed_min, s.kick_speed_max));
  REFLEX_TRY(range("kick_interval_s", s.kick_interval_min_s, s.kick_interval_max_s));
  if (fx) REFLEX_TRY(load_effects(r, fx, s.effects));
  if (auto v = validate(s); !v) return fail(v.error().code, path + ": " + v.error().message);
  return s;
}

}  // namespace reflex::sim
