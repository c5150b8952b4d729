// The compiled YMP table against an independent float implementation, for every YUV triple.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/ymp.hpp"

using namespace reflex::vision;

namespace {
// Oracle: single precision, its own phase convention (atan2f in radians, mapped to [0, 2pi)).
struct FloatRegion {
  float y0, y1, m0, m1, p0, p1;  // p in radians
};
bool in_region(const FloatRegion& r, float y, float m, float p) {
  if (y < r.y0 || y > r.y1 || m < r.m0 || m > r.m1) return false;
  return r.p0 <= r.p1 ? (p >= r.p0 && p <= r.p1) : (p >= r.p0 || p <= r.p1);
}
// How close (m, p) is to a region's M or P boundary (for rounding differences float vs double).
float boundary_gap(const FloatRegion& r, float m, float p) {
  const float d2r = 3.14159265f / 180.f;
  float g = std::min(std::fabs(m - r.m0), std::fabs(m - r.m1));
  g = std::min(g, std::min(std::fabs(p - r.p0), std::fabs(p - r.p1)) / d2r);
  // Phase 0 and 2pi are the same angle.
  g = std::min(g, std::min(std::fabs(p - 2 * 3.14159265f - r.p0), std::fabs(p + 2 * 3.14159265f - r.p1)) / d2r);
  return g;
}
}  // namespace

TEST(Ymp, EveryYuvTripleMatchesFloatOracle) {
  ColourConfig cfg = default_colour_config();
  // Add a wrapping phase range so the wrap path is exercised too.
  cfg.classes.push_back(ColourClassConfig{ColourClass::magenta, YmpRange{10, 250, 100, 182, 350, 8}, 0, 0});
  cfg.allow_overlap = true;
  const ColourTable t = compile(cfg);
  std::vector<FloatRegion> regs;
  std::vector<ClassMask> bits;
  const float d2r = 3.14159265f / 180.f;
  for (const auto& c : cfg.classes) {
    const auto& r = c.range;
    regs.push_back({float(r.y_min), float(r.y_max), float(r.m_min), float(r.m_max), float(r.p_from) * d2r, float(r.p_to) * d2r});
    bits.push_back(bit(c.cls));
  }
  long mismatches = 0, near_boundary = 0, per_class_hits[8] = {};
  for (int u = 0; u < 256; ++u) {
    for (int v = 0; v < 256; ++v) {
      const float du = float(u) - 128.f, dv = float(v) - 128.f;
      const float m = std::sqrt(du * du + dv * dv);
      float p = std::atan2(dv, du);
      if (p < 0) p += 2 * 3.14159265f;
      for (int y = 0; y < 256; ++y) {
        ClassMask want = 0;
        float gap = 1e9f;
        for (std::size_t k = 0; k < regs.size(); ++k) {
          if (in_region(regs[k], float(y), m, p)) want = ClassMask(want | bits[k]);
          gap = std::min(gap, boundary_gap(regs[k], m, p));
        }
        const ClassMask got = t.classify(std::uint8_t(y), std::uint8_t(u), std::uint8_t(v));
        for (int b = 0; b < 8; ++b) per_class_hits[b] += (got >> b) & 1;
        if (got != want) {
          ++mismatches;
          // Only rounding at a boundary may differ (float vs double atan2/sqrt).
          if (gap < 1e-3f) ++near_boundary;
          else ADD_FAILURE() << "Y=" << y << " U=" << u << " V=" << v << " table " << int(got) << " oracle " << int(want);
          if (mismatches - near_boundary > 20) return;
        }
      }
    }
  }
  EXPECT_EQ(mismatches, near_boundary);
  EXPECT_LT(mismatches, 256L * 64);  // a handful of UV cells on exact boundaries, times 256 Y values
  for (const auto& c : cfg.classes) EXPECT_GT(per_class_hits[static_cast<int>(c.cls)], 1000) << to_string(c.cls);
}

TEST(Ymp, RowClassificationEqualsPerPixel) {
  const ColourTable t = compile(default_colour_config());
  std::vector<std::uint8_t> row(2 * 512);
  std::uint32_t s = 12345;
  for (auto& b : row) { s = s * 1664525u + 1013904223u; b = std::uint8_t(s >> 24); }
  std::vector<ClassMask> out(512);
  t.classify_yuyv_row(row.data(), 512, out.data());
  for (int x = 0; x < 512; ++x) {
    const std::uint8_t* pair = row.data() + (x / 2) * 4;
    ASSERT_EQ(out[std::size_t(x)], t.classify(pair[(x & 1) * 2], pair[1], pair[3])) << x;
  }
}

TEST(Ymp, ClassBitsEqualTheTableAndCandidatesNeverMissAPair) {
  // ClassBits answers exactly what the table does for its class, for every (Y, U, V); candidates()
  // never leaves out a pair (or a 2-row mean) that is in the class, at any row length and offset.
  const ColourTable t = compile(default_colour_config());
  for (const ColourClass c : {ColourClass::ball, ColourClass::field, ColourClass::yellow}) {
    const ClassBits b(t, c);
    for (int y = 0; y < 256; y += 3)
      for (int u = 0; u < 256; ++u)
        for (int v = 0; v < 256; ++v) {
          ASSERT_EQ(b.test(std::uint8_t(y), std::uint8_t(u), std::uint8_t(v)),
                    (t.classify(std::uint8_t(y), std::uint8_t(u), std::uint8_t(v)) & bit(c)) != 0)
              << int(c) << " " << y << " " << u << " " << v;
        }
    std::vector<std::uint8_t> a(4 * 300), below(4 * 300);
    std::uint32_t s = 777;
    int hits = 0;
    for (int trial = 0; trial < 200; ++trial) {
      for (auto* r : {&a, &below})
        for (auto& x : *r) { s = s * 1664525u + 1013904223u; x = std::uint8_t(s >> 24); }
      const int first = trial % 7, pairs = 1 + (trial * 37) % 290;
      std::uint64_t bits[8];
      for (const bool blocks : {false, true}) {
        const std::uint8_t* pa = a.data() + 4 * first;
        const std::uint8_t* pb = (blocks ? below.data() : a.data()) + 4 * first;
        const bool any = b.candidates(pa, pb, pairs, bits);
        bool any_in = false;
        for (int p = 0; p < pairs; ++p) {
          const bool in = b.test_mean_of_pairs(pa + 4 * p, pb + 4 * p);
          const bool cand = (bits[p >> 6] >> (p & 63)) & 1u;
          ASSERT_TRUE(!in || cand) << trial << " " << p;
          any_in = any_in || cand;
          hits += in;
        }
        ASSERT_EQ(any, any_in) << trial;
      }
    }
    if (c == ColourClass::ball) {
      EXPECT_GT(hits, 0);  // the random rows do hold ball colours
    }
  }
}

TEST(Ymp, DefinitionSpotValues) {
  const Ymp a = to_ymp(100, 128 + 30, 128 + 40);
  EXPECT_DOUBLE_EQ(a.m, 50.0);
  EXPECT_NEAR(a.p, std::atan2(40.0, 30.0) * 180 / M_PI, 1e-9);
  EXPECT_NEAR(to_ymp(0, 128, 0).p, 270.0, 1e-9);  // V below 128: phase in [180, 360)
  EXPECT_EQ(ColourTable{}.classify(1, 2, 3), 0);
}
