// pman.conf: CAMBADA's own file reads (its comment line included, which CAMBADA's masters stop
// at), and every malformed line is named with file:line.
#include <gtest/gtest.h>

#include "linux_side/pman/pman_conf.hpp"

namespace pm = reflex::pman;

TEST(PmanConf, ReadsCambadasTable) {
  auto v = pm::parse_pman_conf("# Process configuration file - omnidirectional camera\n"
                               "# Process_name Process_period Process_initphase Process_deadline Process_priority\n"
                               "agent1     1 0 10000 50\nbasedaemon  1 0 99999 40\n\n  HWcomm1\t4 2 10000 45   # tab and comment\n",
                               "pman.conf");
  ASSERT_TRUE(v) << v.error().message;
  ASSERT_EQ(v->size(), 3u);
  EXPECT_EQ((*v)[0].name, "agent1");
  EXPECT_EQ((*v)[1].deadline_us, 99999);
  EXPECT_EQ((*v)[1].priority, 40);
  EXPECT_EQ((*v)[2].name, "HWcomm1");
  EXPECT_EQ((*v)[2].period, 4);
  EXPECT_EQ((*v)[2].phase, 2);
  EXPECT_EQ((*v)[2].line, 6);
}

struct Bad {
  const char* text;
  const char* message;
};

class PmanConfMalformed : public ::testing::TestWithParam<Bad> {};

TEST_P(PmanConfMalformed, PreciseMessage) {
  auto v = pm::parse_pman_conf(GetParam().text, "p.conf");
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().message, GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Catalogue, PmanConfMalformed,
    ::testing::Values(
        Bad{"a 1 0 100\n", "p.conf:1: expected 'name period phase deadline priority', got 4 columns ('a 1 0 100')"},
        Bad{"a 1 0 100 50 7\n", "p.conf:1: expected 'name period phase deadline priority', got 6 columns ('a 1 0 100 50 7')"},
        Bad{"\na x 0 100 50\n", "p.conf:2: a: period 'x' is not a number"},
        Bad{"a 0 0 100 50\n", "p.conf:1: a: period 0 is out of range (1..1073741824)"},
        Bad{"a 1 -1 100 50\n", "p.conf:1: a: phase -1 is out of range (0..1073741824)"},
        Bad{"a 1 0 0 50\n", "p.conf:1: a: deadline 0 is out of range (1..1073741824)"},
        Bad{"a 1 0 100 120\n", "p.conf:1: a: priority 120 is out of range (0..99)"},
        Bad{"a 1 0 100 99999999999999999999\n", "p.conf:1: a: priority '99999999999999999999' is not a number"},
        Bad{"a 1 0 100 50\na 2 0 100 50\n", "p.conf:2: process a listed twice (first at line 1)"},
        Bad{"a_name_that_is_much_longer_than_32 1 0 100 50\n",
            "p.conf:1: process name 'a_name_that_is_much_longer_than_32' is longer than 32 characters"},
        Bad{"caf\xc3\xa9 1 0 100 50\n", "p.conf:1: process name 'caf\\xc3\\xa9' is not printable ASCII"}));

TEST(PmanConf, AtMostTwentyProcesses) {
  std::string t;
  for (int i = 0; i < 21; ++i) t += "p" + std::to_string(i) + " 1 0 100 50\n";
  auto v = pm::parse_pman_conf(t, "p.conf");
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().message, "p.conf:21: more than 20 processes (PMAN's PROC_TABLE_SIZE)");
}
