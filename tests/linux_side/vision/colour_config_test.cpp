// Colour calibration files: the shipped file, round trips, and errors that name file, line and key.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "linux_side/vision/colour_config.hpp"

using namespace reflex::vision;

namespace {
std::string src_dir() {
  const char* d = std::getenv("REFLEX_SOURCE_DIR");
  return d ? d : ".";
}
std::string err(const std::string& yaml) {
  auto r = parse_colour_config(yaml, "colours.yaml");
  return r ? std::string("<ok>") : r.error().message;
}
const std::string kHead = "version: 1\nclasses:\n";
}  // namespace

TEST(ColourConfig, ShippedFileLoadsAndEqualsBuiltInDefaults) {
  auto r = load_colour_config(src_dir() + "/config/colours.yaml");
  ASSERT_TRUE(r) << r.error().message;
  const auto d = default_colour_config();
  ASSERT_EQ(r->classes.size(), d.classes.size());
  for (const auto& c : d.classes) {
    const auto* f = r->find(c.cls);
    ASSERT_NE(f, nullptr) << to_string(c.cls);
    EXPECT_EQ(f->range.y_min, c.range.y_min);
    EXPECT_EQ(f->range.y_max, c.range.y_max);
    EXPECT_EQ(f->range.m_min, c.range.m_min);
    EXPECT_EQ(f->range.m_max, c.range.m_max);
    EXPECT_EQ(f->range.p_from, c.range.p_from);
    EXPECT_EQ(f->range.p_to, c.range.p_to);
  }
}

TEST(ColourConfig, RoundTripsThroughYamlAndFile) {
  auto cfg = default_colour_config();
  cfg.classes[2].may_overlap = bit(ColourClass::field);
  cfg.classes.push_back(ColourClassConfig{ColourClass::magenta, YmpRange{10, 250, 100, 182, 20, 60}, 0, 0});
  const std::string path = ::testing::TempDir() + "/colours_rt.yaml";
  ASSERT_TRUE(save_colour_config(cfg, path));
  auto back = load_colour_config(path);
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_EQ(back->classes.size(), cfg.classes.size());
  EXPECT_EQ(back->classes[2].may_overlap, bit(ColourClass::field));
  EXPECT_EQ(back->classes.back().range.p_from, 20);
  EXPECT_GT(back->classes.back().line, 0);
  // Same table.
  const auto a = compile(cfg), b = compile(*back);
  for (int u = 0; u < 256; u += 3)
    for (int v = 0; v < 256; v += 3) ASSERT_EQ(a.uv(std::uint8_t(u), std::uint8_t(v)), b.uv(std::uint8_t(u), std::uint8_t(v)));
}

TEST(ColourConfig, BadRangeNamesLineAndKey) {
  const auto e = err(kHead + "  ball: { y: [40, 230], m: [60, 182], p: [105, 145] }\n  field: { y: [200, 100], m: [0, 10], p: [0, 10] }\n");
  EXPECT_NE(e.find("colours.yaml:4: classes.field.y: min 200 > max 100"), std::string::npos) << e;
  const auto e2 = err(kHead + "  ball: { y: [40, 230], m: [60, 300], p: [105, 145] }\n");
  EXPECT_NE(e2.find("colours.yaml:3: classes.ball.m"), std::string::npos) << e2;
  const auto e3 = err(kHead + "  ball: { y: [40, 230], m: [60, 100], p: [105, 400] }\n");
  EXPECT_NE(e3.find("classes.ball.p"), std::string::npos) << e3;
  const auto e4 = err(kHead + "  ball: { y: [40], m: [60, 100], p: [105, 140] }\n");
  EXPECT_NE(e4.find("colours.yaml:3: classes.ball.y: expected [min, max]"), std::string::npos) << e4;
  const auto e5 = err(kHead + "  ball: { y: [40, x], m: [60, 100], p: [105, 140] }\n");
  EXPECT_NE(e5.find("classes.ball.y: expected two numbers"), std::string::npos) << e5;
  const auto e6 = err(kHead + "  ball: { y: [40, 200], m: [60, 100] }\n");
  EXPECT_NE(e6.find("classes.ball: missing p range"), std::string::npos) << e6;
}

TEST(ColourConfig, UnknownNamesAreErrors) {
  const auto e = err(kHead + "  ball: { y: [40, 230], m: [60, 182], p: [105, 145] }\n  orange: { y: [0, 1], m: [0, 1], p: [0, 1] }\n");
  EXPECT_NE(e.find("colours.yaml:4: classes.orange: unknown colour class (known: ball, field"), std::string::npos) << e;
  const auto e2 = err(kHead + "  ball: { y: [40, 230], m: [60, 182], p: [105, 145], hue: [1, 2] }\n");
  EXPECT_NE(e2.find("classes.ball.hue: unknown key"), std::string::npos) << e2;
  const auto e3 = err("version: 1\ncolors:\n  ball: {}\n");
  EXPECT_NE(e3.find("colours.yaml:2: colors: unknown key"), std::string::npos) << e3;
  const auto e4 = err(kHead + "  ball: { y: [40, 230], m: [60, 182], p: [105, 145], overlaps: [grass] }\n");
  EXPECT_NE(e4.find("unknown colour class 'grass'"), std::string::npos) << e4;
  const auto e5 = err("version: 2\nclasses: {}\n");
  EXPECT_NE(e5.find("version: 2 is not supported"), std::string::npos) << e5;
  const auto e6 = err(kHead + "  ball: { y: [40, 230], m: [60, 182], p: [105, 145] }\n  ball: { y: [40, 230], m: [60, 182], p: [105, 145] }\n");
  EXPECT_NE(e6.find("defined twice"), std::string::npos) << e6;
  const auto e7 = err("version: 1\nclasses: [\n");
  EXPECT_NE(e7.find("colours.yaml:"), std::string::npos) << e7;
  EXPECT_FALSE(load_colour_config("/nonexistent/colours.yaml"));
}

TEST(ColourConfig, OverlapsAreErrorsUnlessAllowed) {
  const std::string two = "  ball: { y: [40, 230], m: [60, 182], p: [105, 145] }\n  yellow: { y: [120, 255], m: [50, 182], p: [140, 175] }\n";
  const auto e = err(kHead + two);
  EXPECT_NE(e.find("colours.yaml:4: classes.yellow: overlaps classes.ball (line 3)"), std::string::npos) << e;
  EXPECT_EQ(err("version: 1\nallow_overlap: true\nclasses:\n" + two), "<ok>");
  EXPECT_EQ(err(kHead + "  ball: { y: [40, 230], m: [60, 182], p: [105, 145], overlaps: [yellow] }\n  yellow: { y: [120, 255], m: [50, 182], p: [140, 175] }\n"), "<ok>");
  // Every file defines the class the ball detector searches (ball_class, default ball).
  const std::string ball = "  ball: { y: [40, 230], m: [60, 182], p: [105, 145] }\n";
  const auto nb = err(kHead + "  line: { y: [190, 255], m: [0, 20], p: [0, 360] }\n");
  EXPECT_NE(nb.find("ball_class: 'ball' is not one of the classes defined"), std::string::npos) << nb;
  // Disjoint Y ranges do not overlap even with the same chroma.
  EXPECT_EQ(err(kHead + "  line: { y: [190, 255], m: [0, 20], p: [0, 360] }\n  obstacle: { y: [0, 60], m: [0, 20], p: [0, 360] }\n" + ball), "<ok>");
  // Phase ranges wrapping through 0 are overlap-checked as wrapped.
  const auto w = err(kHead + "  blue: { y: [0, 255], m: [40, 182], p: [350, 10] }\n  magenta: { y: [0, 255], m: [40, 182], p: [5, 30] }\n" + ball);
  EXPECT_NE(w.find("overlaps classes.blue"), std::string::npos) << w;
  EXPECT_EQ(err(kHead + "  blue: { y: [0, 255], m: [40, 182], p: [350, 10] }\n  magenta: { y: [0, 255], m: [40, 182], p: [12, 30] }\n" + ball), "<ok>");
}
