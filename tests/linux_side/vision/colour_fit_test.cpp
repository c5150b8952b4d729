// Colour fitting (reflex-calibrate's core): a class whose box reaches down to near grey gets every
// phase, a coloured class keeps its hue.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "linux_side/vision/calibrate/colour_fit.hpp"
#include "linux_side/vision/ymp.hpp"

using namespace reflex;
using namespace reflex::vision;
using namespace reflex::vision::calibrate;

namespace {
ClassSamples samples_of(ColourClass c, int y0, int u0, int v0, int spread) {
  ClassSamples s;
  s.cls = c;
  for (int i = 0; i < 600; ++i)
    s.yuv.push_back(capture::Yuv8{static_cast<std::uint8_t>(y0 + i % 11), static_cast<std::uint8_t>(u0 + i % spread),
                                  static_cast<std::uint8_t>(v0 + (i / spread) % spread)});
  return s;
}
}  // namespace

// White lines seen through a slight colour cast: M 2..16 around a hue (median above the
// achromatic threshold). Without the cast the same lines are grey, so the box must not keep a hue.
TEST(ColourFit, NearGreyClassGetsEveryPhase) {
  const auto line = samples_of(ColourClass::line, 200, 112, 132, 15);
  const auto field = samples_of(ColourClass::field, 90, 100, 80, 6);
  const auto ball = samples_of(ColourClass::ball, 140, 60, 220, 6);
  double mmin = 1e9, mmax = 0;
  for (const auto& q : line.yuv) {
    const Ymp p = to_ymp(q.y, q.u, q.v);
    mmin = std::min(mmin, p.m), mmax = std::max(mmax, p.m);
  }
  ASSERT_LT(mmin, 6.0);
  ASSERT_GT(mmax, 12.0);
  FitOptions o;
  {
    std::vector<double> ms;
    for (const auto& q : line.yuv) ms.push_back(to_ymp(q.y, q.u, q.v).m);
    std::nth_element(ms.begin(), ms.begin() + static_cast<long>(ms.size() / 2), ms.end());
    ASSERT_GE(ms[ms.size() / 2], o.achromatic_m) << "the samples must not be achromatic: the rule is for tinted greys";
  }
  auto r = fit_colours({line, field, ball}, o);
  ASSERT_TRUE(r) << r.error().message;
  const YmpRange* l = nullptr;
  const YmpRange* f = nullptr;
  for (const auto& c : r->classes) {
    if (c.cls == ColourClass::line) l = &c.range;
    if (c.cls == ColourClass::field) f = &c.range;
  }
  ASSERT_TRUE(l && f);
  EXPECT_EQ(l->m_min, 0.0);
  EXPECT_EQ(l->p_from, 0.0);
  EXPECT_EQ(l->p_to, 360.0);
  EXPECT_GT(f->m_min, 10.0);  // the carpet keeps its hue
  EXPECT_LT(f->p_to - f->p_from, 90.0);
}
