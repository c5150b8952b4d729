// Colour calibration: YAML parsing with located errors, validation, writing, compilation.
#include "linux_side/vision/colour_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace reflex::vision {
namespace {

std::string where(const std::string& source, const YAML::Node& n) {
  const auto m = n.Mark();
  return source + ":" + std::to_string(m.line >= 0 ? m.line + 1 : 0);
}
std::string where(const std::string& source, int line) { return source + ":" + std::to_string(line); }

Unexpected<Error> bad(const std::string& at, const std::string& key, const std::string& what) {
  return fail(Errc::parse, at + ": " + key + ": " + what);
}

std::string fmt_num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

// A [lo, hi] pair of numbers.
Result<std::pair<double, double>> read_pair(const std::string& src, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 2) return bad(where(src, n), key, "expected [min, max]");
  double a = 0, b = 0;
  try {
    a = n[0].as<double>();
    b = n[1].as<double>();
  } catch (const YAML::Exception&) {
    return bad(where(src, n), key, "expected two numbers, e.g. [30, 230]");
  }
  return std::pair{a, b};
}

Result<void> check_range(const ColourClassConfig& c, const std::string& src) {
  const auto& r = c.range;
  const std::string key = "classes." + std::string(to_string(c.cls));
  const auto at = where(src, c.line);
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in(r.y_min, 0, 255) || !in(r.y_max, 0, 255))
    return bad(at, key + ".y", "[" + fmt_num(r.y_min) + ", " + fmt_num(r.y_max) + "] must lie in [0, 255]");
  if (r.y_min > r.y_max) return bad(at, key + ".y", "min " + fmt_num(r.y_min) + " > max " + fmt_num(r.y_max));
  if (!in(r.m_min, 0, 182) || !in(r.m_max, 0, 182))
    return bad(at, key + ".m", "[" + fmt_num(r.m_min) + ", " + fmt_num(r.m_max) + "] must lie in [0, 182] (|(U-128, V-128)| <= 181.02)");
  if (r.m_min > r.m_max) return bad(at, key + ".m", "min " + fmt_num(r.m_min) + " > max " + fmt_num(r.m_max));
  if (!in(r.p_from, 0, 360) || !in(r.p_to, 0, 360))
    return bad(at, key + ".p", "[" + fmt_num(r.p_from) + ", " + fmt_num(r.p_to) +
                                   "] must lie in [0, 360] degrees (a range through 0 is written [from, to] with from > to)");
  return {};
}

}  // namespace

const ColourClassConfig* ColourConfig::find(ColourClass c) const noexcept {
  for (const auto& k : classes)
    if (k.cls == c) return &k;
  return nullptr;
}

Result<void> validate(const ColourConfig& cfg) {
  if (cfg.version != 1)
    return fail(Errc::version_mismatch, cfg.source + ": version: " + std::to_string(cfg.version) + " is not supported (expected 1)");
  ClassMask seen = 0;
  for (const auto& c : cfg.classes) seen = static_cast<ClassMask>(seen | bit(c.cls));
  if (!(seen & bit(cfg.ball_class)))
    return fail(Errc::invalid_argument, cfg.source + ": ball_class: '" + std::string(to_string(cfg.ball_class)) +
                                            "' is not one of the classes defined under classes");
  seen = 0;
  for (const auto& c : cfg.classes) {
    if (seen & bit(c.cls))
      return bad(where(cfg.source, c.line), "classes." + std::string(to_string(c.cls)), "defined twice");
    seen = static_cast<ClassMask>(seen | bit(c.cls));
    if (auto r = check_range(c, cfg.source); !r) return r;
  }
  if (cfg.allow_overlap) return {};
  // Exact overlap test: a Y in both Y ranges and a (U, V) in both MP regions.
  for (std::size_t i = 0; i < cfg.classes.size(); ++i) {
    for (std::size_t j = i + 1; j < cfg.classes.size(); ++j) {
      const auto& a = cfg.classes[i];
      const auto& b = cfg.classes[j];
      if ((a.may_overlap & bit(b.cls)) || (b.may_overlap & bit(a.cls))) continue;
      if (a.range.y_max < b.range.y_min || b.range.y_max < a.range.y_min) continue;
      for (int u = 0; u < 256; ++u) {
        for (int v = 0; v < 256; ++v) {
          const Ymp q = to_ymp(0, static_cast<std::uint8_t>(u), static_cast<std::uint8_t>(v));
          if (a.range.contains_mp(q.m, q.p) && b.range.contains_mp(q.m, q.p)) {
            const std::string an(to_string(a.cls)), bn(to_string(b.cls));
            return fail(Errc::invalid_argument,
                        where(cfg.source, b.line) + ": classes." + bn + ": overlaps classes." + an + " (line " +
                            std::to_string(a.line) + ") at e.g. U=" + std::to_string(u) + " V=" + std::to_string(v) +
                            " (M=" + fmt_num(q.m) + ", P=" + fmt_num(q.p) + ") for Y in [" +
                            fmt_num(std::max(a.range.y_min, b.range.y_min)) + ", " +
                            fmt_num(std::min(a.range.y_max, b.range.y_max)) + "]; narrow a range, add 'overlaps: [" + an +
                            "]' to " + bn + ", or set allow_overlap: true");
          }
        }
      }
    }
  }
  return {};
}

Result<ColourConfig> parse_colour_config(const std::string& text, const std::string& src) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    return fail(Errc::parse, src + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax: " + e.msg);
  }
  if (!root.IsMap()) return fail(Errc::parse, src + ": expected a mapping with 'version' and 'classes'");
  ColourConfig cfg;
  cfg.source = src;
  try {
    for (const auto& kv : root) {
      const auto key = kv.first.as<std::string>();
      if (key == "version") {
        cfg.version = kv.second.as<int>();
      } else if (key == "allow_overlap") {
        cfg.allow_overlap = kv.second.as<bool>();
      } else if (key == "colour_range") {
        const auto r = capture::colour_range_from_name(kv.second.as<std::string>());
        if (!r) return bad(where(src, kv.second), key, "'" + kv.second.as<std::string>() + "' is not studio or full");
        cfg.range = *r;
      } else if (key == "ball_class") {
        if (!colour_class_from_name(kv.second.as<std::string>(), cfg.ball_class))
          return bad(where(src, kv.second), key, "'" + kv.second.as<std::string>() + "' is not a colour class");
      } else if (key == "classes") {
        if (!kv.second.IsMap()) return bad(where(src, kv.second), "classes", "expected a mapping of class name to ranges");
        for (const auto& ck : kv.second) {
          const auto name = ck.first.as<std::string>();
          ColourClassConfig c;
          c.line = ck.first.Mark().line + 1;
          const std::string ckey = "classes." + name;
          if (!colour_class_from_name(name, c.cls)) {
            std::string known;
            for (auto n : kColourClassNames) known += (known.empty() ? "" : ", ") + std::string(n);
            return bad(where(src, ck.first), ckey, "unknown colour class (known: " + known + ")");
          }
          if (!ck.second.IsMap()) return bad(where(src, ck.second), ckey, "expected { y: [..], m: [..], p: [..] }");
          bool has_y = false, has_m = false, has_p = false;
          for (const auto& f : ck.second) {
            const auto fk = f.first.as<std::string>();
            const auto fkey = ckey + "." + fk;
            if (fk == "y" || fk == "m" || fk == "p") {
              auto pr = read_pair(src, f.second, fkey);
              if (!pr) return Unexpected<Error>{pr.error()};
              if (fk == "y") { c.range.y_min = pr->first; c.range.y_max = pr->second; has_y = true; }
              if (fk == "m") { c.range.m_min = pr->first; c.range.m_max = pr->second; has_m = true; }
              if (fk == "p") { c.range.p_from = pr->first; c.range.p_to = pr->second; has_p = true; }
            } else if (fk == "overlaps") {
              if (!f.second.IsSequence()) return bad(where(src, f.second), fkey, "expected a list of class names");
              for (const auto& o : f.second) {
                ColourClass oc{};
                const auto on = o.as<std::string>();
                if (!colour_class_from_name(on, oc)) return bad(where(src, o), fkey, "unknown colour class '" + on + "'");
                c.may_overlap = static_cast<ClassMask>(c.may_overlap | bit(oc));
              }
            } else {
              return bad(where(src, f.first), fkey, "unknown key (expected y, m, p, overlaps)");
            }
          }
          if (!has_y || !has_m || !has_p)
            return bad(where(src, ck.first), ckey, std::string("missing ") + (!has_y ? "y" : !has_m ? "m" : "p") + " range");
          cfg.classes.push_back(c);
        }
      } else {
        return bad(where(src, kv.first), key, "unknown key (expected version, colour_range, ball_class, allow_overlap, classes)");
      }
    }
  } catch (const YAML::Exception& e) {
    return fail(Errc::parse, src + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (auto v = validate(cfg); !v) return Unexpected<Error>{v.error()};
  return cfg;
}

Result<ColourConfig> load_colour_config(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Unexpected<Error>{errno_error(Errc::not_found, "cannot open colour calibration " + path)};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_colour_config(ss.str(), path);
}

std::string to_yaml(const ColourConfig& cfg) {
  YAML::Emitter e;
  e << YAML::Comment("Colour calibration: one YMP region per class (Y of YUV; M, P = modulus, phase in degrees of (U-128, V-128)).")
    << YAML::Newline;
  e << YAML::BeginMap;
  e << YAML::Key << "version" << YAML::Value << cfg.version;
  e << YAML::Key << "colour_range" << YAML::Value << std::string(capture::to_string(cfg.range));
  e << YAML::Key << "ball_class" << YAML::Value << std::string(to_string(cfg.ball_class));
  e << YAML::Key << "allow_overlap" << YAML::Value << cfg.allow_overlap;
  e << YAML::Key << "classes" << YAML::Value << YAML::BeginMap;
  for (const auto& c : cfg.classes) {
    e << YAML::Key << std::string(to_string(c.cls)) << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "y" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.range.y_min << c.range.y_max << YAML::EndSeq;
    e << YAML::Key << "m" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.range.m_min << c.range.m_max << YAML::EndSeq;
    e << YAML::Key << "p" << YAML::Value << YAML::Flow << YAML::BeginSeq << c.range.p_from << c.range.p_to << YAML::EndSeq;
    if (c.may_overlap) {
      e << YAML::Key << "overlaps" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (int i = 0; i < kColourClassCount; ++i)
        if ((c.may_overlap >> i) & 1u) e << std::string(kColourClassNames[static_cast<std::size_t>(i)]);
      e << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  e << YAML::EndMap << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

Result<void> save_colour_config(const ColourConfig& cfg, const std::string& path) {
  if (auto v = validate(cfg); !v) return v;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) return Unexpected<Error>{errno_error(Errc::io, "write colour calibration " + tmp)};
    f << to_yaml(cfg);
    if (!f.flush()) return Unexpected<Error>{errno_error(Errc::io, "write colour calibration " + tmp)};
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return Unexpected<Error>{errno_error(Errc::io, "rename " + tmp + " -> " + path)};
  return {};
}

ColourTable compile(const ColourConfig& cfg, ColourRange frames) {
  ColourTable t;
  for (const auto& c : cfg.classes) t.add(c.cls, c.range);
  t.set_ranges(cfg.range, frames);
  t.set_ball_class(cfg.ball_class);
  return t;
}

}  // namespace reflex::vision

namespace reflex::vision {

ColourConfig default_colour_config() {
  // Keep in step with config/colours.yaml (a test checks they agree).
  ColourConfig c;
  c.source = "<built-in colours>";
  auto add = [&](ColourClass k, YmpRange r, ClassMask ov = 0) { c.classes.push_back(ColourClassConfig{k, r, ov, 0}); };
  add(ColourClass::ball, {30, 230, 28, 182, 110, 148});
  add(ColourClass::field, {30, 170, 14, 110, 205, 275});
  add(ColourClass::line, {150, 255, 0, 6, 0, 360});
  add(ColourClass::blue, {15, 170, 18, 182, 300, 5});
  add(ColourClass::yellow, {60, 255, 25, 182, 152, 185});
  add(ColourClass::obstacle, {0, 75, 0, 12, 0, 360});
  return c;
}

}  // namespace reflex::vision
