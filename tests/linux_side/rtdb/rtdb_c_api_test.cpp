// The CAMBADA C API end to end: DB_init from the environment (REFLEX_RTDB_CONF, AGENT,
// REFLEX_RTDB_NAME) on the robot's own config/rtdb.conf, the C-compiled round trip, the simulator's
// calls (DB_init_all, DB_put_in, DB_get_from, second team), and a CAMBADA table found where CAMBADA
// puts it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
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
  char x[8] = "x";
  EXPECT_EQ(DB_put(0, x), -1);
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
    if (DB_put(ball, &b) != static_cast<int>(sizeof b) || DB_put(health, &h) != static_cast<int>(sizeof h)) ++bad;
    if (DB_get(self, ball, &b) < 0 || DB_get(self, health, &h) < 0) ++bad;
    if (DB_get(self, 999, &b) != -1) ++bad;
  }
  EXPECT_EQ(reflex::test::allocations(), before);
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(b.frame_seq, 999u);
}

// The simulator's way: one process opens every agent's RTDB, writes into each with DB_put_in and
// reads with DB_get_from; a second team lives in regions of its own (SECOND_RTDB / MAX_AGENTS + n).
TEST_F(RtdbCApi, InitAllHostsEveryAgentAndASecondTeam) {
  const std::string prefix = "reflex.rtdb.test.sim" + std::to_string(::getpid()) + ".";
  ::setenv("REFLEX_RTDB_PREFIX", prefix.c_str(), 1);
  auto cfg = rtdb::load_config(REFLEX_SOURCE_DIR "/config/rtdb.conf", rtdb::TypeRegistry::builtin());
  ASSERT_TRUE(cfg);
  const int ball = cfg->item_index("BALL_OM"), lines = cfg->item_index("FIELD_LINES");
  DB_set_config_file(REFLEX_SOURCE_DIR "/config/rtdb.conf");
  ::unsetenv("REFLEX_RTDB_CONF");
  ASSERT_EQ(DB_init_all(0), 0) << DB_error();
  ASSERT_EQ(DB_init_all(1), 0) << DB_error();
  ReflexBall b{}, out{};
  ReflexFieldLines fl{};
  for (int a = 1; a < static_cast<int>(cfg->agents.size()); ++a) {
    b.frame_seq = static_cast<std::uint64_t>(a);
    EXPECT_EQ(DB_put_in(a, a, ball, &b, 0), static_cast<int>(sizeof b));
    EXPECT_EQ(DB_put_in(a, SELF, lines, &fl, 0), static_cast<int>(sizeof fl));
    b.frame_seq = 100u + static_cast<std::uint64_t>(a);
    EXPECT_EQ(DB_put_in(MAX_AGENTS + a, SELF, ball, &b, 0), static_cast<int>(sizeof b));
  }
  for (int a = 1; a < static_cast<int>(cfg->agents.size()); ++a) {
    ASSERT_GE(DB_get_from(a, SELF, ball, &out), 0);
    EXPECT_EQ(out.frame_seq, static_cast<std::uint64_t>(a));
    ASSERT_GE(DB_get_from(MAX_AGENTS + a, a, ball, &out), 0);
    EXPECT_EQ(out.frame_seq, 100u + static_cast<std::uint64_t>(a)) << "the second team's RTDB is its own";
  }
  for (const char* team : {"", "2."})
    EXPECT_TRUE(rtdb::Rtdb::usage(prefix + team + "robot3").exists) << prefix + team;
  EXPECT_EQ(DB_put(ball, &b), -1) << "DB_init_all does not make a process an agent (as in CAMBADA)";
  DB_free_all(0);
  DB_free_all(1);
  EXPECT_EQ(DB_get_from(2, SELF, ball, &out), -1);
  for (const auto& ag : cfg->agents)
    for (const char* team : {"", "2."}) (void)rtdb::Rtdb::remove(prefix + team + ag.name);
  DB_set_config_file(nullptr);
  ::unsetenv("REFLEX_RTDB_PREFIX");
}

// A CAMBADA program's own table: ../config/rtdb.ini from its working directory, no names.
TEST_F(RtdbCApi, DbInitReadsCambadasTableFromItsLayout) {
  namespace fs = std::filesystem;
  const auto dir = fs::temp_directory_path() / ("reflex-rtdb-capi-" + std::to_string(::getpid()));
  fs::create_directories(dir / "bin");
  fs::create_directories(dir / "config");
  std::ofstream(dir / "config/rtdb.ini") << "##\n## rtdb.ini IS AN AUTOGEN FILE, DO NOT EDIT. \n##\n\n\n"
                                             "# 0    BASE_STATION\n2    260      1   s\n\n"
                                             "# 1    CAMBADA_1\n0    408      1   s\n1    2        1   s\n"
                                             "8    3        1   l\n\n"
                                             "# 2    CAMBADA_2\n0    408      1   s\n1    2        1   s\n8    3        1   l\n\n";
  const auto cwd = fs::current_path();
  fs::current_path(dir / "bin");
  ::unsetenv("REFLEX_RTDB_CONF");
  ::setenv("AGENT", "1", 1);  // CAMBADA's AGENT is a number
  ASSERT_EQ(DB_init(), 0) << DB_error();
  unsigned char robot[408], kick[3] = {1, 2, 3}, back[408];
  std::memset(robot, 0x42, sizeof robot);
  EXPECT_EQ(DB_put(0, robot), 408);
  EXPECT_EQ(DB_put(8, kick), 3);
  EXPECT_GE(DB_get(SELF, 0, back), 0);
  EXPECT_EQ(std::memcmp(robot, back, sizeof robot), 0);
  EXPECT_EQ(DB_put(2, robot), -1) << "item 2 is the base station's";
  RTDBconf_var rec[MAX_RECS];
  ASSERT_EQ(DB_comm_ini(rec), 2);
  EXPECT_EQ(rec[0].id, 0);
  EXPECT_EQ(rec[0].size, 408);
  EXPECT_EQ(rec[1].id, 1);
  EXPECT_EQ(rec[1].period, 1);
  EXPECT_EQ(DB_comm_put(2, 1, 2, kick, 7), 2);
  EXPECT_GE(DB_get(2, 1, back), 7);
  DB_free();
  fs::current_path(cwd);
  fs::remove_all(dir);
  (void)rtdb::Rtdb::remove("reflex.rtdb.CAMBADA_1");
}
