// Tracker registry: every kind creates, names round-trip, unknown kinds are errors.
#include <gtest/gtest.h>

#include "linux_side/vision/colour_config.hpp"
#include "linux_side/vision/tracker_registry.hpp"

using namespace reflex::vision;

TEST(TrackerRegistry, EveryKindCreatesWithItsName) {
  const ColourTable t = compile(default_colour_config());
  for (auto k : tracker_kinds()) {
    for (auto [w, h] : {std::pair{320, 240}, std::pair{640, 480}}) {
      auto r = make_tracker(k, TrackerSetup{w, h, &t, nullptr});
      ASSERT_TRUE(r) << k << ": " << r.error().message;
      EXPECT_EQ((*r)->kind(), k);
      EXPECT_EQ((*r)->width(), w);
    }
  }
  EXPECT_EQ(tracker_kinds().size(), 10u);
}

TEST(TrackerRegistry, UnknownKindAndMissingTableAreErrors) {
  const ColourTable t = compile(default_colour_config());
  auto r = make_tracker("ball_rear", TrackerSetup{320, 240, &t, nullptr});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("unknown tracker kind 'ball_rear' (known: ball_front"), std::string::npos);
  EXPECT_FALSE(make_tracker("ball_front", TrackerSetup{320, 240, nullptr, nullptr}));
  EXPECT_FALSE(make_tracker("ball_front", TrackerSetup{321, 240, &t, nullptr}));
}
