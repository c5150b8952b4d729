// SampleValidator: each kind of bad or foreign sample is refused under its own reason and
// counted; agent ids are owned by one participant at a time.
#include "linux_side/team/sample_check.hpp"

#include <gtest/gtest.h>

#include "tests/support/alloc_counter.hpp"

using namespace std::chrono_literals;
using reflex::TimePoint;
using namespace reflex::team;

namespace {
TeamSchema schema() {
  TeamSchema s;
  s.team = "blue";
  s.item_count = 4;
  s.agents = {{"robot1", {{0, "BALL", 48, 50ms}, {1, "OBST", 160, 50ms}}},
              {"robot2", {{0, "BALL", 48, 50ms}}},
              {"BASE_STATION", {{3, "COACH", 8, 100ms}}}};
  return s;
}
ParticipantId pid(std::uint8_t b) {
  ParticipantId p{};
  p[0] = b;
  return p;
}
SampleMeta item(int agent, int id, std::size_t size, std::uint8_t who, std::string_view team = "blue") {
  SampleMeta m;
  m.team = team;
  m.agent = agent;
  m.is_item = true;
  m.item = id;
  m.payload_size = size;
  m.source = pid(who);
  return m;
}
TimePoint at(reflex::Duration d) { return TimePoint(d); }
}  // namespace

TEST(TeamSampleCheck, AcceptsAGoodSample) {
  auto s = schema();
  SampleValidator v(s, 1, pid(1), 300ms);
  EXPECT_FALSE(v.check(item(0, 0, 48, 10), at(0ms)));
  EXPECT_FALSE(v.check(item(2, 3, 8, 12), at(0ms)));
  EXPECT_EQ(v.counters().accepted, 2u);
  EXPECT_EQ(v.counters().total_rejected(), 0u);
}

TEST(TeamSampleCheck, EachBadSampleHasItsReason) {
  auto s = schema();
  SampleValidator v(s, 1, pid(1), 300ms);
  EXPECT_EQ(v.check(item(0, 0, 48, 10, "red"), at(0ms)), Reject::foreign_team);
  EXPECT_EQ(v.check(item(7, 0, 48, 10), at(0ms)), Reject::unknown_agent);
  EXPECT_EQ(v.check(item(-1, 0, 48, 10), at(0ms)), Reject::unknown_agent);
  EXPECT_EQ(v.check(item(0, 9, 48, 10), at(0ms)), Reject::unknown_item);
  EXPECT_EQ(v.check(item(0, 3, 8, 10), at(0ms)), Reject::not_shared);
  EXPECT_EQ(v.check(item(0, 0, 47, 10), at(0ms)), Reject::wrong_size);
  EXPECT_EQ(v.check(item(1, 0, 48, 10), at(0ms)), Reject::own_agent);
  auto named = item(0, 0, 48, 10);
  named.is_item = false;
  named.agent_name = "robot2";  // a beacon whose number and name disagree
  EXPECT_EQ(v.check(named, at(0ms)), Reject::unknown_agent);
  const auto& c = v.counters();
  EXPECT_EQ(c[Reject::foreign_team], 1u);
  EXPECT_EQ(c[Reject::unknown_agent], 3u);
  EXPECT_EQ(c[Reject::unknown_item], 1u);
  EXPECT_EQ(c[Reject::not_shared], 1u);
  EXPECT_EQ(c[Reject::wrong_size], 1u);
  EXPECT_EQ(c[Reject::own_agent], 1u);
  EXPECT_EQ(c.accepted, 0u);
  EXPECT_EQ(v.rejected_from(0), 5u);
  EXPECT_NE(v.last_reject().find("unknown_agent"), std::string::npos) << v.last_reject();
  EXPECT_FALSE(v.owner(0)) << "refused samples take no claim";
}

TEST(TeamSampleCheck, AnAgentIdClaimedByTwoParticipants) {
  auto s = schema();
  SampleValidator v(s, 1, pid(1), 300ms);
  EXPECT_FALSE(v.check(item(0, 0, 48, 10), at(0ms)));
  EXPECT_EQ(v.check(item(0, 0, 48, 11), at(100ms)), Reject::duplicate_agent);
  EXPECT_FALSE(v.check(item(0, 0, 48, 10), at(200ms)));
  EXPECT_EQ(v.owner(0), pid(10));
  // The owner is reported lost: the id is free for the restarted robot (a new participant).
  v.release(0);
  EXPECT_FALSE(v.check(item(0, 0, 48, 11), at(250ms)));
  EXPECT_EQ(v.owner(0), pid(11));
  // The old participant is silent past the claim timeout... and so is the new one: a third may take it.
  EXPECT_FALSE(v.check(item(0, 0, 48, 12), at(600ms)));
  EXPECT_EQ(v.counters()[Reject::duplicate_agent], 1u);
}

// Counting allocator for this test binary: proves the validator's hot path allocates nothing.
REFLEX_TEST_COUNT_ALLOCATIONS();

TEST(TeamSampleCheck, CheckAllocatesNothingAcceptedOrRefused) {
  auto s = schema();
  SampleValidator v(s, 1, pid(1), 300ms);
  (void)v.check(item(0, 0, 48, 10), at(0ms));
  const auto before = reflex::test::allocations();
  for (int k = 0; k < 1000; ++k) {
    (void)v.check(item(0, 0, 48, 10), at(std::chrono::milliseconds(k)));
    (void)v.check(item(0, 0, 48, 11, "a-foreign-team-with-a-rather-long-name"), at(std::chrono::milliseconds(k)));
    (void)v.check(item(0, 9, 48, 10), at(std::chrono::milliseconds(k)));
    (void)v.check(item(0, 0, 48, 11), at(std::chrono::milliseconds(k)));  // duplicate claim
  }
  EXPECT_EQ(reflex::test::allocations() - before, 0u);
  EXPECT_EQ(v.counters().accepted, 1001u);
  EXPECT_EQ(v.counters().total_rejected(), 3000u);
}

TEST(TeamSampleCheck, ImplausibleTimesAreMalformedAndNeverClaimAnId) {
  auto s = schema();
  SampleValidator v(s, 1, pid(1), 300ms, Plausibility{24h, 30s});
  auto timed = [](std::uint32_t age_ms, std::uint32_t rem, std::optional<reflex::Duration> skew) {
    SampleMeta m = item(0, 0, 48, 10);
    m.has_age = true;
    m.age_ms = age_ms;
    m.age_us_rem = rem;
    m.has_source_time = skew.has_value();
    if (skew) m.source_skew = *skew;
    return m;
  };
  EXPECT_EQ(v.check(timed(5, 0, 1h), at(0ms)), Reject::malformed);
  EXPECT_NE(v.last_reject().find("source timestamp +3600.0 s"), std::string::npos) << v.last_reject();
  EXPECT_EQ(v.check(timed(5, 0, -31s), at(0ms)), Reject::malformed);
  EXPECT_EQ(v.check(timed(0xFFFFFFFFu, 0, 0s), at(0ms)), Reject::malformed);
  EXPECT_NE(v.last_reject().find("age 4294967295 ms"), std::string::npos) << v.last_reject();
  EXPECT_EQ(v.check(timed(5, 1000, 0s), at(0ms)), Reject::malformed);
  EXPECT_NE(v.last_reject().find("remainder 1000 us"), std::string::npos) << v.last_reject();
  EXPECT_EQ(v.counters()[Reject::malformed], 4u);
  EXPECT_FALSE(v.owner(0)) << "an implausible sample must not claim the agent id";
  // Within the bounds: accepted.
  EXPECT_FALSE(v.check(timed(86'399'999, 999, 29s), at(0ms)));
  EXPECT_EQ(v.counters().accepted, 1u);
}
