// The CAMBADA C API end to end: DB_init from the environment (REFLEX_RTDB_CONF, AGENT,
// REFLEX_RTDB_NAME) on the robot's own config/rtdb.conf, then the C-compiled round trip.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "linux_side/rtdb/include/reflex_items.h"
#include "linux_side/rtdb/include/rtdb.h"
#include "linux_side/rtdb/rtdb.hpp"
#include "tests/support/alloc_counter.hpp"

extern "C" int reflex_c_round_trip(int ball_id, int lines_id, int mate, int base, int base_item);

namespace rtdb = reflex::rtdb;

// Counting operator new: DB_put / DB_get must not allocate.
REFLEX_TEST_COUNT_ALLOCATIONS();

class RtdbCApi : public ::testing::Test {
 protected:
  void SetUp() override {
    name_ = "reflex.rtdb.test.c." + std::to_string(::getpid());
    ::setenv("REFLEX_RTDB_CONF", REFLEX_SOURCE_DIR "/config/rtdb.conf", 1);
    ::setenv("REFLEX_RTDB_NAME", name_.c_str(), 1);
    (void)rtdb::Rtdb::remove(name_);
  }
  void TearDown() override {
    DB_free();
    (void)rtdb::Rtdb::remove(name_);
    ::unsetenv("REFLEX_RTDB_NAME");
    ::unsetenv("AGENT");
  }
  std::string name_;
};

TEST_F(RtdbCApi, RoundTripFromC) {
  ::setenv("AGENT", "robot2", 1);
  auto cfg = rtdb::load_config(REFLEX_SOURCE_DIR "/config/rtdb.conf", rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(cfg);
  EXPECT_EQ(Whoami(), cfg->agent_index("robot2"));  // before DB_init: $AGENT and the config
  const int rc = reflex_c_round_trip(cfg->item_index("BALL_FR"), cfg->item_index("FIELD_LINES"),
                                     cfg->agent_index("robot3"), cfg->agent_index("BASE_STATION"),
                                     cfg->item_index("GAME_STATE"));
  EXPECT_EQ(rc, 0) << "failed step " << rc << ": " << DB_error();
}

TEST_F(RtdbCApi, WhoamiFollowsAgentNumber) {
  ::setenv("AGENT", "4", 1);
  ASSERT_EQ(DB_init(), 0) << DB_error();
  EXPECT_EQ(Whoami(), 4);
}

TEST_F(RtdbCApi, InitFailsWithAReasonForAnUnknownAgent) {
  ::setenv("AGENT", "robot9", 1);
  EXPECT_EQ(Whoami(), -1);
  EXPECT_EQ(DB_init(), -1);
  EXPECT_NE(std::string(DB_error()).find("AGENT=robot9 is not an agent of"), std::string::npos) << DB_error();
  EXPECT_EQ(DB_put(0, "x"), -1);
}

TEST_F(RtdbCApi, InitFailsForAMissingConfig) {
  ::setenv("AGENT", "robot1", 1);
  ::setenv("REFLEX_RTDB_CONF", "/nonexistent/rtdb.conf", 1);
  EXPECT_EQ(DB_init(), -1);
  EXPECT_NE(std::string(DB_error()).find("REFLEX_RTDB_CONF=/nonexistent/rtdb.conf"), std::string::npos) << DB_error();
}

TEST_F(RtdbCApi, PutAndGetDoNotAllocate) {
  ::setenv("AGENT", "robot1", 1);
  ASSERT_EQ(DB_init(), 0) << DB_error();
  auto cfg = rtdb::load_config(REFLEX_SOURCE_DIR "/config/rtdb.conf", rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(cfg);
  const int ball = cfg->item_index("BALL_OM"), health = cfg->item_index("VISION_HEALTH");
  ReflexBall b{};
  ReflexVisionHealth h{};
  const int self = Whoami();
  const auto before = reflex::test::allocations();
  int bad = 0;
  for (int i = 0; i < 1000; ++i) {
    b.frame_seq = static_cast<std::uint64_t>(i);
    if (DB_put(ball, &b) != 0 || DB_put(health, &h) != 0) ++bad;
    if (DB_get(self, ball, &b) < 0 || DB_get(self, health, &h) < 0) ++bad;
    if (DB_get(self, 999, &b) != -1) ++bad;
  }
  EXPECT_EQ(reflex::test::allocations(), before);
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(b.frame_seq, 999u);
}
